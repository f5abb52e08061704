# `landmesh finish` once every shard of shards.yaml is complete (run.sh
# applies it after `kubectl wait --for=condition=complete job/landmesh-shards`):
# builds the 3D Tiles levels above the shards and writes scene.wrl,
# tileset.json, index.html, preview.png and report.json into /shared/run.
# It exits 2, writing nothing, when a shard is missing or failed (named in
# its log: kubectl logs job/landmesh-finish).
apiVersion: batch/v1
kind: Job
metadata:
  name: landmesh-finish
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: finish
          image: landmesh:latest
          command: [landmesh, finish, --out, /shared/run, --threads, "2"]
          env:
            - name: GLIBC_TUNABLES   # glibc's heap on transparent huge pages (fewer page faults; see the README)
              value: glibc.malloc.hugetlb=1
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: landmesh-shared
