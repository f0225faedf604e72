# kubectl apply -k deploy/kubernetes
#
# The worker token Secret is not part of it (see secret-example.yaml); create it first.
# Image: built from the repository with `docker build -f deploy/Dockerfile .`; point the
# placeholder at your registry here, e.g.
#   kustomize edit set image ghcr.io/demcal/demcal=registry.example.org/demcal:0.1.0
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: demcal
resources:
  - namespace.yaml
  - server.yaml
  - workers.yaml
images:
  - name: ghcr.io/demcal/demcal
    newTag: latest
