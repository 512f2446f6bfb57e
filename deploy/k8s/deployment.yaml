apiVersion: apps/v1
kind: Deployment
metadata:
  name: kplan
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/component: server
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      # preStop delay (5 s) + drain (FLAGS_drain_seconds, 20 s) + margin.
      terminationGracePeriodSeconds: 35
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # The container runtime's default syscall filter (the Pod Security
        # Standard "restricted" asks for it).
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: kplan
          image: kplan
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: kplan-flags
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          # Native gRPC probes (grpc.health.v1, service "").
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 10
            failureThreshold: 3
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 30
          lifecycle:
            # Let endpoints drop the pod before the server stops accepting.
            preStop:
              exec:
                command: ["sleep", "5"]
          resources:
            requests:
              cpu: "500m"
              memory: "512Mi"
            limits:
              cpu: "2"
              memory: "2Gi"
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
