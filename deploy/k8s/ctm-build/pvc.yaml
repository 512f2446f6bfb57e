# Shared volume of the build: /data/shards/ holds each shard's table and
# checkpoint, /data/table.kctm the merged result. Every pod mounts it at
# once, so it needs a ReadWriteMany class (NFS, CephFS, EFS, Filestore...):
# set storageClassName to one of the cluster's. Size: about twice the
# largest table per shard (table + checkpoint) times SHARDS, plus the
# result (docs/ctm-build.md).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: kplan-ctm-data
  labels:
    app.kubernetes.io/name: kplan
    app.kubernetes.io/component: ctm-build
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs
  resources:
    requests:
      storage: 20Gi
