# Headless: the DNS name reach-server resolves to one A record per ready pod, which the
# trainer's entrypoint turns into one --server per replica (session affinity by design).
apiVersion: v1
kind: Service
metadata:
  name: reach-server
  labels:
    app.kubernetes.io/name: reach-server
    app.kubernetes.io/part-of: reach
spec:
  clusterIP: None
  publishNotReadyAddresses: false
  selector:
    app.kubernetes.io/name: reach-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
