# One locus-server per rover, on a ground-station cluster: a StatefulSet whose
# pod N (locus-server-N) serves rover N, each with its RocksDB store on a
# persistent volume of its own (volumeClaimTemplates), kept across restarts
# and rescheduling. Probes ask the gRPC health service (grpc.health.v1):
# readiness takes a pod out of its Service while the store cannot write or
# the server drains on SIGTERM; liveness restarts it only after minutes of
# NOT_SERVING; the startup probe gives a large store time to be listed.
#
#   kubectl apply -f deploy/kubernetes/locus-server.yaml
#
# Pods speak plaintext gRPC on the cluster network, which the NetworkPolicy
# below limits to the gRPC ingress (where the rovers' TLS ends) and the
# kubelet's probes; every call but health still needs a bearer token
# (--token_file, from the Secret locus-tokens: server/README.md, "Who may do
# what"). Image: deploy/container/Dockerfile.
apiVersion: v1
kind: Service
metadata:
  name: locus-server
  labels: {app.kubernetes.io/name: locus-server}
spec:
  clusterIP: None  # headless: locus-server-N.locus-server gives each pod its name
  selector: {app.kubernetes.io/name: locus-server}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
---
# Rover 0's address (one such Service per rover, selecting its pod by name);
# route the ingress's TLS host for rover 0 here.
apiVersion: v1
kind: Service
metadata:
  name: locus-rover-0
  labels: {app.kubernetes.io/name: locus-server}
spec:
  selector:
    app.kubernetes.io/name: locus-server
    statefulset.kubernetes.io/pod-name: locus-server-0
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
---
apiVersion: v1
kind: Service
metadata:
  name: locus-rover-1
  labels: {app.kubernetes.io/name: locus-server}
spec:
  selector:
    app.kubernetes.io/name: locus-server
    statefulset.kubernetes.io/pod-name: locus-server-1
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: locus-server
  labels: {app.kubernetes.io/name: locus-server}
spec:
  serviceName: locus-server
  replicas: 2  # one per rover
  podManagementPolicy: Parallel
  selector:
    matchLabels: {app.kubernetes.io/name: locus-server}
  template:
    metadata:
      labels: {app.kubernetes.io/name: locus-server}
    spec:
      # SIGTERM drains: health NOT_SERVING, calls finish within --shutdown_grace_s.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: locus-server
          image: locus:0.1.0
          command:
            - locus-server
            - --listen=0.0.0.0:50051
            - --store=rocksdb:/var/lib/locus/store
            - --insecure_listen_anywhere
            - --token_file=/etc/locus/tokens/tokens
            - --cache_mb=256
            - --retain_mb=20000
            - --shutdown_grace_s=10
          ports:
            - {name: grpc, containerPort: 50051}
          volumeMounts:
            - {name: store, mountPath: /var/lib/locus}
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
            periodSeconds: 5
            failureThreshold: 120  # 10 min to list a large store
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 30  # NOT_SERVING (a full disk) for 5 min: restart
      volumes:
        - name: tokens
          secret:
            secretName: locus-tokens
            defaultMode: 0440
  volumeClaimTemplates:
    - metadata:
        name: store
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 50Gi}
---
# Plaintext gRPC only from the ingress controller's namespace (label it
# locus.dev/grpc-ingress=true); the kubelet's probes come from the node.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: locus-server
spec:
  podSelector:
    matchLabels: {app.kubernetes.io/name: locus-server}
  policyTypes: [Ingress]
  ingress:
    - from:
        - namespaceSelector:
            matchLabels: {locus.dev/grpc-ingress: "true"}
      ports:
        - {port: 50051, protocol: TCP}
