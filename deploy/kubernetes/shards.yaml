# The shards of a sharded landmesh run: a Kubernetes Indexed Job, one shard
# per completion index. Kubernetes gives each pod JOB_COMPLETION_INDEX
# (0 .. completions-1), which `--shard auto/N` reads; N must equal
# `completions`. `parallelism` is how many shards run at once (any number up
# to completions: shards wait for nobody). A pod that is evicted or fails is
# started again for the same index, and --resume makes it finish what the
# last one left, with the same bytes. When every index has succeeded, the
# Job is complete and finish.yaml runs once (run.sh waits for it).
apiVersion: batch/v1
kind: Job
metadata:
  name: landmesh-shards
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 24
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: landmesh:latest   # built from deploy/kubernetes/Dockerfile
          command:
            - landmesh
            - run
            - --dsm
            - /shared/input/dsm.tif
            - --ortho
            - /shared/input/ortho.tif
            - --out
            - /shared/run
            - --formats
            - vrml,obj,3dtiles
            - --threads
            - "2"
            - --shard
            - auto/8
            - --resume
            - --quiet
          env:
            - name: GLIBC_TUNABLES   # glibc's heap on transparent huge pages (fewer page faults; see the README)
              value: glibc.malloc.hugetlb=1
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: landmesh-shared
