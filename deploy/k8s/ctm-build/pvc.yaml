# Shared volume of the build: /data/shards/ holds each shard's table and
# checkpoint, /data/table.kctm the merged result. Every pod mounts it at
# once, so it needs a ReadWriteMany class (NFS, CephFS, EFS, Filestore...):
# set storageClassName to one of the cluster's. Size: a table or checkpoint
# of counts is a few MB (2.4 MB for 1.3e10 (4,5) machines), two per shard
# while it runs, plus the result (docs/ctm-build.md).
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
      storage: 5Gi
