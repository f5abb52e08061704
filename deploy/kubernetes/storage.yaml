# The folder every shard shares: a ReadWriteMany volume (NFS, CephFS, a
# cloud file store: any storage class that gives POSIX locks across nodes).
# The inputs go under /shared/input, the run's output under /shared/run.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: landmesh-shared
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 500Gi
  # storageClassName: nfs-client   # your cluster's ReadWriteMany class
