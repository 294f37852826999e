# The deploy/k8s service with TLS (and, optionally, mutual TLS):
#   kubectl apply -k deploy/k8s-tls        (render only: kubectl kustomize deploy/k8s-tls)
# Needs the Secret slithers-tls with tls.crt, tls.key and ca.crt, as cert-manager writes it
# (kubectl create secret generic slithers-tls --from-file=tls.crt --from-file=tls.key
#  --from-file=ca.crt), its certificate valid for the DNS name `slithers` (the Service), and the
# Secret slithers-auth of deploy/k8s.
# Kubernetes' native gRPC probes speak plaintext only, so the probes become `slithers health`
# exec probes; the CLI takes its TLS settings from the SLITHERS_TLS_* variables set below.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
# `bases` and `patchesJson6902` (not `resources` and `patches`): the forms every kustomize
# renders, Debian 12's kubectl 1.20 (kustomize v2) included, which the manifest test uses; newer
# kustomize versions accept them with a deprecation note.
bases:
  - ../k8s
patchesJson6902:
  - target:
      group: apps
      version: v1
      kind: Deployment
      name: slithers
    path: tls-patch.yaml
