# JSON patch (RFC 6902) of the server container of deploy/k8s/deployment.yaml (containers/0).
# Mutual TLS: also add SLITHERS_TLS_CLIENT_CA=/etc/slithers/tls/ca.crt, and give the probes a
# client certificate (SLITHERS_TLS_CLIENT_CERT / SLITHERS_TLS_CLIENT_KEY) signed by that CA.
- op: add
  path: /spec/template/spec/volumes/-
  value:
    name: tls
    secret:
      secretName: slithers-tls
      defaultMode: 0440
- op: add
  path: /spec/template/spec/containers/0/volumeMounts/-
  value: {name: tls, mountPath: /etc/slithers/tls, readOnly: true}
# The server's certificate and key.
- op: add
  path: /spec/template/spec/containers/0/env/-
  value: {name: SLITHERS_TLS_CERT, value: /etc/slithers/tls/tls.crt}
- op: add
  path: /spec/template/spec/containers/0/env/-
  value: {name: SLITHERS_TLS_KEY, value: /etc/slithers/tls/tls.key}
# For the `slithers health` probes inside the container: trust the CA, check the Service name.
- op: add
  path: /spec/template/spec/containers/0/env/-
  value: {name: SLITHERS_TLS_CA, value: /etc/slithers/tls/ca.crt}
- op: add
  path: /spec/template/spec/containers/0/env/-
  value: {name: SLITHERS_TLS_SERVER_NAME, value: slithers}
- op: replace
  path: /spec/template/spec/containers/0/startupProbe
  value:
    exec:
      command: ["/usr/local/bin/slithers", "health", "--server", "127.0.0.1:50051"]
    periodSeconds: 2
    timeoutSeconds: 2
    failureThreshold: 30
- op: replace
  path: /spec/template/spec/containers/0/readinessProbe
  value:
    exec:
      command: ["/usr/local/bin/slithers", "health", "--server", "127.0.0.1:50051"]
    periodSeconds: 5
    timeoutSeconds: 2
    failureThreshold: 1
- op: replace
  path: /spec/template/spec/containers/0/livenessProbe
  value:
    exec:
      command: ["/usr/local/bin/slithers", "health", "--server", "127.0.0.1:50051"]
    periodSeconds: 10
    timeoutSeconds: 5
    failureThreshold: 3
