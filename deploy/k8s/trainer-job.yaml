# One training run of rl_client/experiments/default.yaml against the reach-server replicas.
apiVersion: batch/v1
kind: Job
metadata:
  name: reach-train
  labels:
    app.kubernetes.io/name: reach-train
    app.kubernetes.io/part-of: reach
spec:
  backoffLimit: 3
  template:
    metadata:
      labels:
        app.kubernetes.io/name: reach-train
        app.kubernetes.io/part-of: reach
    spec:
      # A failed trainer restarts in place and resumes from its checkpoint on the volume.
      restartPolicy: OnFailure
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: trainer
          image: reach-agent:latest
          imagePullPolicy: IfNotPresent
          env:
            # The headless Service's name (same namespace); its A records are the ready pods.
            # reach-agent puts sessions on each of them and resolves the name again when it
            # recovers from a lost pod, so a replacement pod takes over its sessions.
            - name: REACH_SERVERS
              value: dns:///reach-server:50051
            # Start only once every replica is ready (keep equal to the Deployment's replicas),
            # so the first sessions spread over all of them.
            - name: REACH_MIN_SERVERS
              value: "2"
            - name: REACH_WAIT_S
              value: "300"
            - name: REACH_CONFIG
              value: /opt/reach/experiments/default.yaml
            - name: REACH_OUT
              value: /runs/default
            # Empty: the experiment's 18000 episodes.
            - name: REACH_EPISODES
              value: ""
          volumeMounts:
            - name: runs
              mountPath: /runs
            - name: tmp
              mountPath: /tmp
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
      volumes:
        - name: runs
          persistentVolumeClaim:
            claimName: reach-runs
        - name: tmp
          emptyDir: {}
