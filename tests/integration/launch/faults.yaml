# The five stages replaying in real time under usvt-launch, for the kill-one-stage tests: the replay is aligned to
# the wall clock (a restarted ingest skips what it missed), the tracker snapshots every frame into a state file.
launch:
  order: [sync, detect, cluster, track, ingest]
  common_args: [--dds-config, "{dds_config}", --domain, "{domain}", --log-level, "{log_level}"]
  stop_timeout_s: 10
  restart_backoff_s: 0.2
  max_restarts: 3
  health_period_s: 0
  stages:
    sync:
      command: [usvt-sync, --config, "{config_dir}/sync.yaml", --dataset, "{dataset}"]
    detect:
      command: [usvt-detect, --config, "{config_dir}/detect.yaml", --dataset, "{dataset}", --backend, file]
    cluster:
      command: [usvt-cluster, --config, "{config_dir}/cluster.yaml"]
    track:
      command: [usvt-track, --config, "{config_dir}/track.yaml", --out, "{out}", --state-file, "{out}.state",
                --snapshot-every, "1", --exit-after-sequence, --eos-grace-ms, "1500"]
    ingest:
      command: [usvt-ingest, --config, "{config_dir}/ingest.yaml", --dataset, "{dataset}", --seq, "{seq}",
                --wall-epoch-ns, "{replay_epoch_ns}", --quiet]
