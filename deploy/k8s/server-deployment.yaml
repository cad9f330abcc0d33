# reach-server replicas. Each replica keeps its sessions in memory: the trainer talks to
# every pod directly (through the headless Service), never through a load balancer.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: reach-server
  labels:
    app.kubernetes.io/name: reach-server
    app.kubernetes.io/part-of: reach
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: reach-server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: reach-server
        app.kubernetes.io/part-of: reach
    spec:
      automountServiceAccountToken: false
      terminationGracePeriodSeconds: 10
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: server
          image: reach-server:latest
          imagePullPolicy: IfNotPresent
          args:
            - --listen=0.0.0.0:50051
            # Plaintext inside the cluster network; restrict it with a NetworkPolicy or
            # use --tls-cert/--tls-key (docs/remote.md).
            - --allow-remote
            - --insecure
            # Hardware concurrency in a pod is the node's core count, not the CPU limit.
            - --threads=2
            - --max-sessions=64
            - --log-level=info
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          # Native gRPC probes (Kubernetes >= 1.24) on grpc.health.v1.Health, service "":
          # the server reports SERVING once it listens and NOT_SERVING while shutting down.
          # They speak plaintext only: with --tls-cert use an exec probe with the image's
          # reach-health-probe and --tls-ca instead (docs/containers.md).
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          resources:
            requests:
              cpu: "1"
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
