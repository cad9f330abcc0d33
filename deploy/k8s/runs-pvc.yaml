# Results and checkpoints of training runs; a restarted trainer resumes from them.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: reach-runs
  labels:
    app.kubernetes.io/part-of: reach
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 1Gi
