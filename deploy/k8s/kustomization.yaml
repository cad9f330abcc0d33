# kubectl apply -k deploy/k8s   (set the image names for your registry under images:)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - server-deployment.yaml
  - server-service.yaml
  - runs-pvc.yaml
  - trainer-job.yaml
images:
  - name: reach-server
    newTag: latest
  - name: reach-agent
    newTag: latest
