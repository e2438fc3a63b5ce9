# The paper's experiment as a Kubernetes Indexed Job: one shard per completion index, each writing
# its slice into a shared volume; then merge them (see README, "Sharded runs"):
#
#   kubectl apply -f deploy/kubernetes-experiment.yaml
#   kubectl wait --for=condition=complete job/empowernav-experiment --timeout=1h
#   # in any pod that mounts the volume:
#   empowernav experiment merge /results/shards/* --out /results/paper
#
# The image holds the repository (assets/) and a release build of empowernav at
# /empowernav/target/release/empowernav; build and push your own, e.g. from a Dockerfile that runs
# `cargo build --release --no-default-features` (no visualiser needed).
apiVersion: batch/v1
kind: Job
metadata:
  name: empowernav-experiment
spec:
  completions: 8
  parallelism: 8
  completionMode: Indexed
  backoffLimit: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/empowernav:latest
          workingDir: /empowernav
          command: ["/bin/sh", "-c"]
          # Kubernetes numbers completions from 0; --shard counts from 1.
          args:
            - >-
              I=$((JOB_COMPLETION_INDEX + 1)) &&
              target/release/empowernav experiment --config assets/configs/paper.toml
              --out /results/shards/$I --shard $I/8
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: empowernav-results
