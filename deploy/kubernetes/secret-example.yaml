# The shape of the worker token Secret. Not listed in kustomization.yaml on purpose: a real token
# does not belong in git. Create the token on the server and the Secret from it:
#
#   TOKEN=$(kubectl -n demcal exec demcal-0 -- \
#       demcal token create --role worker --label kubernetes --db /data/demcal.sqlite)
#   kubectl -n demcal create secret generic demcal-worker-token --from-literal=token="$TOKEN"
#
# or fill in the placeholder below and `kubectl apply -f` a copy kept out of the repository
# (or hand it to sealed-secrets, SOPS or an external secrets operator).
apiVersion: v1
kind: Secret
metadata:
  name: demcal-worker-token
  namespace: demcal
  labels:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: worker
type: Opaque
stringData:
  token: REPLACE-WITH-A-WORKER-TOKEN
