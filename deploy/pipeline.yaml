# usvt-launch: the five stage processes on one host, replaying a dataset sequence in real time.
#   usvt-launch deploy/pipeline.yaml --var dataset=out/demo/data --var seq=mini-lake-glare --var out=tracks.txt
# Variables: {config_dir} {dds_config} {domain} {log_level} {deploy_dir} from the command line, {run_id} (this
# launch) and {replay_epoch_ns} (2 s after it) from the launcher; the rest below
# or --var NAME=VALUE. Stages start in `order` and stop in reverse (SIGTERM, SIGKILL after stop_timeout_s).
launch:
  order: [sync, detect, cluster, track, ingest]
  defaults: [tracker=bytetrack, rcm=on, detector=file, rate=1, out=tracks.txt]
  common_args: [--dds-config, "{dds_config}", --domain, "{domain}", --log-level, "{log_level}"]
  stop_timeout_s: 10
  restart_backoff_s: 0.5
  max_restarts: 5
  health_period_s: 2
  stages:
    sync:
      command: [usvt-sync, --config, "{config_dir}/sync.yaml", --dataset, "{dataset}"]
    detect:
      command: [usvt-detect, --config, "{config_dir}/detect.yaml", --dataset, "{dataset}", --backend,
                "{detector}"]
    cluster:
      command: [usvt-cluster, --config, "{config_dir}/cluster.yaml"]
    track:
      # The state file keeps track ids unique across a restart of this stage (resumed only by this run:
      # {run_id}); a restarted tracker appends to {out}.
      command: [usvt-track, --config, "{config_dir}/track.yaml", --tracker, "{tracker}", --rcm, "{rcm}",
                --out, "{out}", --state-file, "{out}.state", --run-id, "{run_id}", --snapshot-every, "10"]
    ingest:
      # Finishing the replay is the end of its job: not restarted after a clean exit. The replay is aligned to
      # the wall clock ({replay_epoch_ns}: 2 s after the launch), so a restarted ingest skips what it missed
      # instead of starting again at frame 1.
      command: [usvt-ingest, --config, "{config_dir}/ingest.yaml", --dataset, "{dataset}", --seq, "{seq}",
                --rate, "{rate}", --wall-epoch-ns, "{replay_epoch_ns}", --quiet]
      restart: on-failure
