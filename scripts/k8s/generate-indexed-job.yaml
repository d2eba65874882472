# A sharded `posecast generate` on Kubernetes: an Indexed Job whose pod I (JOB_COMPLETION_INDEX,
# 0..N-1) renders shard I of N into /data/parts/shard-I on a shared volume, then a merge Job that
# assembles the parts into /data/out, byte-identical to a single `posecast generate` of the same
# scenario, seed and --frames. Kubernetes has no job dependencies: apply the volume and the
# generate Job, wait for it, then apply the merge Job (each object is labelled with its step):
#
#   kubectl apply -f scripts/k8s/generate-indexed-job.yaml -l posecast-step=generate
#   kubectl wait --for=condition=complete job/posecast-generate --timeout=24h
#   kubectl apply -f scripts/k8s/generate-indexed-job.yaml -l posecast-step=merge
#   kubectl wait --for=condition=complete job/posecast-merge --timeout=6h
#
# Before applying, set:
#   - image: both Jobs' `image: your-registry/posecast:latest` is a placeholder: an image of your
#     own with the posecast binary on PATH (with its plug-in and shipped data, as
#     `cmake --install build --prefix P` lays them out) and a POSIX shell;
#   - N: the generate Job's `completions` and its SHARDS variable, and the merge Job's SHARDS,
#     must be the same number; `parallelism` is how many pods run at once;
#   - SCENARIO, FRAMES and SEED in the generate Job (empty: the embedded default scenario, every
#     frame, the scenario's seed); the merge takes them from the parts;
#   - the volume: the claim must be ReadWriteMany (NFS, CephFS, a cloud file store) so that all
#     pods see it; set its storageClassName and size.
# A pod's CPU request is the threads posecast uses (POSECAST_THREADS). The sizes to expect
# (frames per core-second, bytes per frame, how many shards): README, "Scale-out on Slurm and
# Kubernetes". Rerunning a failed index resumes its part folder.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: posecast-data
  labels: {app: posecast, posecast-step: generate}
spec:
  accessModes: [ReadWriteMany]
  # storageClassName: your-rwx-class
  resources:
    requests:
      storage: 100Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: posecast-generate
  labels: {app: posecast, posecast-step: generate}
spec:
  completionMode: Indexed
  completions: 4 # N: keep equal to SHARDS below and in the merge Job
  parallelism: 4
  backoffLimit: 8 # retries over all indexes; a retried index resumes its part
  template:
    metadata:
      labels: {app: posecast, posecast-step: generate}
    spec:
      restartPolicy: Never
      containers:
        - name: generate
          image: your-registry/posecast:latest # placeholder: your image with posecast on PATH
          env:
            - {name: SHARDS, value: "4"}
            - {name: FRAMES, value: ""} # --frames K; empty: every frame
            - {name: SEED, value: ""} # --seed S; empty: the scenario's
            - {name: SCENARIO, value: ""} # a scenario YAML in the image or on /data; empty: default
            - {name: POSECAST_THREADS, value: "2"} # = the CPU request
          command: [/bin/sh, -c]
          args:
            - |
              set -eu
              set -- --out "/data/parts/shard-$JOB_COMPLETION_INDEX" \
                --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              [ -n "$SCENARIO" ] && set -- "$SCENARIO" "$@"
              [ -n "$FRAMES" ] && set -- "$@" --frames "$FRAMES"
              [ -n "$SEED" ] && set -- "$@" --seed "$SEED"
              echo "posecast-k8s: $(hostname): posecast generate $*"
              exec posecast generate "$@"
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {memory: 4Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: posecast-data}
---
# Apply only after posecast-generate is complete (see the top): it merges shard-0..shard-(N-1).
apiVersion: batch/v1
kind: Job
metadata:
  name: posecast-merge
  labels: {app: posecast, posecast-step: merge}
spec:
  completions: 1
  backoffLimit: 2
  template:
    metadata:
      labels: {app: posecast, posecast-step: merge}
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: your-registry/posecast:latest # placeholder: the same image as the generate Job
          env:
            - {name: SHARDS, value: "4"} # N, as in the generate Job
          command: [/bin/sh, -c]
          args:
            - |
              set -eu
              set --
              i=0
              while [ "$i" -lt "$SHARDS" ]; do set -- "$@" "/data/parts/shard-$i"; i=$((i + 1)); done
              echo "posecast-k8s: posecast merge of $SHARDS parts into /data/out"
              exec posecast merge "$@" --out /data/out
          resources:
            requests: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: posecast-data}
