# The five stages replaying in lockstep with flow control, the tracker restartable (it resumes from a state file
# snapshotted every frame), for the lockstep kill test: a killed tracker must not deadlock ingest. The restarted
# tracker misses the frames that were in flight and never reaches the announced frame count, so the run ends
# with ingest (--exit-when ingest).
launch:
  order: [sync, detect, cluster, track, ingest]
  defaults: [flow_window=8]
  common_args: [--dds-config, "{dds_config}", --domain, "{domain}", --log-level, "{log_level}", --lockstep]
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
                --snapshot-every, "1"]
    ingest:
      command: [usvt-ingest, --config, "{config_dir}/ingest.yaml", --dataset, "{dataset}", --seq, "{seq}",
                --eos-readers, "2", --flow-window, "{flow_window}", --quiet]
      restart: never
