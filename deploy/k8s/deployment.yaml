# The planning service: 3 replicas of slithers-server (stateless; models come from the ConfigMap).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: slithers
  labels:
    app.kubernetes.io/name: slithers
    app.kubernetes.io/component: server
spec:
  replicas: 3
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: slithers
      app.kubernetes.io/component: server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: slithers
        app.kubernetes.io/component: server
    spec:
      # The server's SIGTERM grace (SLITHERS_GRACE_SECONDS = 25) plus 5 s to exit before SIGKILL.
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: slithers
              app.kubernetes.io/component: server
      initContainers:
        # The ConfigMap volume is read-only; copy its model files into the writable repository
        # so that PutRobot/DeleteRobot also work (per pod: such changes are not shared).
        - name: models
          image: slithers:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c", "cp -L /etc/slithers/models/*.json /var/lib/slithers/models/"]
          resources:
            requests: {cpu: 10m, memory: 16Mi}
            limits: {cpu: 100m, memory: 32Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - {name: model-files, mountPath: /etc/slithers/models, readOnly: true}
            - {name: models, mountPath: /var/lib/slithers/models}
      containers:
        - name: server
          image: slithers:0.1.0
          imagePullPolicy: IfNotPresent
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          env:
            - name: SLITHERS_LISTEN
              value: "0.0.0.0:50051"
            - name: SLITHERS_MODEL_DIR
              value: /var/lib/slithers/models
            - name: SLITHERS_LOG_LEVEL
              value: info
            - name: SLITHERS_GRACE_SECONDS
              value: "25"
            # Two concurrent plans per core of the CPU limit (2); more get RESOURCE_EXHAUSTED
            # and the client retries them on another replica.
            - name: SLITHERS_MAX_CONCURRENT_PLANS
              value: "4"
            # PutRobot/DeleteRobot need a bearer token from this file (Secret slithers-auth, key
            # `tokens`: one token per line, optionally followed by the role `write` or `read`;
            # deploy/README.md "Security"). Reads and plans stay open (SLITHERS_AUTH_SCOPE=writes);
            # set SLITHERS_AUTH_SCOPE=all to require a token for every call.
            - name: SLITHERS_AUTH_TOKEN_FILE
              value: /etc/slithers/auth/tokens
            - name: SLITHERS_AUTH_SCOPE
              value: writes
            # Limits (deploy/README.md "Limits"): a Plan may run 5 min, a Track session 1 h;
            # connections are recycled every 10 min so that pods the HPA adds get clients too.
            - name: SLITHERS_MAX_PLAN_SECONDS
              value: "300"
            - name: SLITHERS_MAX_TRACK_SECONDS
              value: "3600"
            - name: SLITHERS_MAX_CONNECTION_AGE_SECONDS
              value: "600"
            - name: SLITHERS_MAX_CONNECTION_AGE_GRACE_SECONDS
              value: "3600"
            - name: SLITHERS_MAX_MESSAGE_BYTES
              value: "16777216"
            # What the plans in progress may hold (paths and queued steps), well inside the
            # container's memory limit: beyond it a Plan gets RESOURCE_EXHAUSTED.
            - name: SLITHERS_MAX_INFLIGHT_BYTES
              value: "268435456"
            # Reported in the x-slithers-replica response metadata: the pod's name.
            - name: SLITHERS_REPLICA_ID
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
          # Native gRPC probes (grpc.health.v1, overall service ""); Kubernetes >= 1.24.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 1
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests:
              cpu: 500m
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - {name: models, mountPath: /var/lib/slithers/models}
            - {name: tmp, mountPath: /tmp}
            - {name: auth, mountPath: /etc/slithers/auth, readOnly: true}
      volumes:
        - name: model-files
          configMap:
            name: slithers-models
        - name: models
          emptyDir:
            sizeLimit: 64Mi
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 16Mi
        # kubectl create secret generic slithers-auth --from-file=tokens=./tokens
        # Not optional: without it the pods wait rather than serve with writes open.
        - name: auth
          secret:
            secretName: slithers-auth
            defaultMode: 0440
            optional: false
