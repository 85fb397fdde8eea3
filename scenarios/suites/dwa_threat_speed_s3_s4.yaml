# Suite: the improved DWA's lateral-threat and speed parameters tuned on S3 (lateral cut-in) and
# S4 (head-on walker). `orchard-nav bench` runs both scenarios' configurations with one combined
# report; `orchard-nav sweep` searches the `sweep.params` below (docs/benchmarks.md, "Sweeps").
# Episode counts here are the small worked example's (docs/benchmarks.md); a real tuning run
# wants hundreds per scenario (--episodes, --holdout-episodes).
name: dwa_threat_speed_s3_s4
description: improved DWA threat braking and speed on cut-ins and head-on walkers
scenarios:
  - file: ../s3_lateral_cut_in.yaml
    episodes: 20              # tuning seeds 3000..3019
    weight: 1.0
  - file: ../s4_head_on.yaml
    episodes: 20              # tuning seeds 4000..4019
    weight: 1.0
sweep:
  method: tpe                 # grid | random | tpe (Optuna's TPE, the [tune] extra)
  candidates: 8
  base: improved              # candidates start from each scenario's `improved` (the shipped defaults)
  sampler_seed: 0
  holdout_seed: 900000        # hold-out seeds 900000.. per scenario, never seen by the search
  holdout_episodes: 30
  top: 3                      # the best 3 (and the defaults) are run on the hold-out seeds
  params:
    ImprovedDWAPlanner.threat_alpha: {low: 0.5, high: 2.0}        # [-] alpha_t of eq. 10 (default 1.0)
    ImprovedDWAPlanner.threat_warn_on: {low: 0.2, high: 0.4}      # [1/s] warn threshold (default 0.25)
    ImprovedDWAPlanner.threat_stop_on: {low: 0.45, high: 0.9}     # [1/s] emergency-stop threshold (default 0.6)
    ImprovedDWAPlanner.warn_speed_ratio: {low: 0.3, high: 0.8}    # [-] speed cap in warn (default 0.5)
    ImprovedDWAPlanner.target_vel_x: {low: 0.25, high: 0.4}       # [m/s] operating speed (default 0.3)
