# Locus in cluster mode on a ground station: stateless locus-server replicas
# (a Deployment) over one PostgreSQL 15 + PostGIS database that the cluster
# does not run. The database is an external dependency, reached through the
# URI in the Secret locus-postgres (key "uri",
# postgresql://locus:PASSWORD@db.example:5432/locus); its high availability
# is PostgreSQL's own (streaming replication behind that address). Any
# replica answers maps for the frames any of them stored, and hears of the
# others' frames through LISTEN/NOTIFY (storage/README.md, "PostgreSQL").
#
#   kubectl create secret generic locus-postgres --from-literal=uri=postgresql://...
#   kubectl create secret generic locus-tokens --from-file=tokens=tokens
#   kubectl apply -f deploy/kubernetes/locus-replicas.yaml
#
# Clients spread their calls over the replicas with gRPC's round_robin over
# the headless Service below: --server dns:///locus-replicas.NAMESPACE.svc:50051
# (every pod's address; client/README.md). Probes ask the gRPC health
# service: a replica is NOT_SERVING from a failed write to the database (it
# cannot be reached) until the database answers again, and while it drains
# on SIGTERM (README.md, "Running in production"). Readiness then takes it out
# of the Service for new clients; liveness restarts it only after minutes,
# since a restart does not bring a database back. A replica started while the
# database is unreachable exits, and Kubernetes starts it again.
apiVersion: v1
kind: Service
metadata:
  name: locus-replicas
  labels: {app.kubernetes.io/name: locus-replicas}
spec:
  clusterIP: None  # headless: the name resolves to every ready replica
  selector: {app.kubernetes.io/name: locus-replicas}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: locus-replicas
  labels: {app.kubernetes.io/name: locus-replicas}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: locus-replicas}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 1, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: locus-replicas}
    spec:
      # SIGTERM drains: health NOT_SERVING, calls finish within --shutdown_grace_s.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      # Replicas on different nodes where there are several.
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels: {app.kubernetes.io/name: locus-replicas}
      containers:
        - name: locus-server
          image: locus:0.1.0
          env:
            - name: LOCUS_PG_URI
              valueFrom:
                secretKeyRef: {name: locus-postgres, key: uri}
          # $(LOCUS_PG_URI) is expanded by Kubernetes, so the password is in
          # no manifest; the server's messages never name it.
          command:
            - locus-server
            - --listen=0.0.0.0:50051
            - --store=postgres:$(LOCUS_PG_URI)
            - --insecure_listen_anywhere
            - --token_file=/etc/locus/tokens/tokens
            - --cache_mb=256
            - --retain_mb=20000
            - --shutdown_grace_s=10
          ports:
            - {name: grpc, containerPort: 50051}
          volumeMounts:
            - {name: tokens, mountPath: /etc/locus/tokens, readOnly: true}
          resources:
            requests: {cpu: "1", memory: 512Mi}
            limits: {memory: 1Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          startupProbe:
            grpc: {port: 50051}
            periodSeconds: 2
            failureThreshold: 30  # the schema migrated and the frames listed within 60 s
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 30  # NOT_SERVING (the database unreachable) for 5 min: restart
      volumes:
        - name: tokens
          secret:
            secretName: locus-tokens
            defaultMode: 0440
---
# Voluntary disruptions (a node drained, an upgrade) leave at least one
# replica serving; the others' clients move to it through round robin.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: locus-replicas
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: locus-replicas}
---
# Plaintext gRPC only from the ingress controller's namespace and the
# clients' (label them locus.dev/grpc-ingress=true); the kubelet's probes
# come from the node. The database is reached outwards (no egress rule).
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: locus-replicas
spec:
  podSelector:
    matchLabels: {app.kubernetes.io/name: locus-replicas}
  policyTypes: [Ingress]
  ingress:
    - from:
        - namespaceSelector:
            matchLabels: {locus.dev/grpc-ingress: "true"}
      ports:
        - {port: 50051, protocol: TCP}
