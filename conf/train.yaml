# python train.py: generate (or reuse) labelled rollouts, train CART, test, save.
defaults:
  - _self_
  - labelling
  - model: cart
  - trainer: cpu
  - logger: wandb
  - callbacks: default
  - eval: after_training
  - experiment: null
  - ablation: null
  - debug: null
  - override hydra/launcher: joblib  # python train.py -m ... runs jobs in parallel processes

resume: false  # true: continue the run in hydra.run.dir (its aggregation rounds) instead of refusing it
overwrite: false  # true: replace a finished run in hydra.run.dir (model.pt, metrics); else refused
ckpt_path: null  # resume training from this Lightning checkpoint (e.g. <run>/checkpoints/last.ckpt)
test: true  # after fitting, test/* of the best checkpoint on the test episodes (data.test_fraction)
tags: []
aggregate:  # on-policy data aggregation after training (cart.aggregation); 0 rounds: off
  rounds: 0
  samples: 256  # labelled samples per round, from the states the current model reaches
  explore: 0.2  # fraction of a round's decisions that execute a random candidate instead
  epochs: 10  # fine-tuning epochs per round, on the base data plus every round so far
  val_trials: 2  # closed-loop trials per method on validation courses after each round (0: none)
  fall_window: 0  # > 0: label only this many decisions up to each of the model's own falls (courses: falls.*)
  # a round's courses with this share of paradox tiles (terrain.paradox_rate's meaning) instead of the
  # terrain's own, so a round sees appearance and feel disagree more often; null: the terrain's
  paradox_rate: null
  rule:  # the decision rule a round drives the model under (eval's keys, meaning as there); null: the
    # model's own (the training-time rule). E.g. speedup_after=3 fall_cost=10: the states a rule chosen
    # on validation reaches, where the model is then driven
    margin: null
    hold: null
    fall_gate: null
    fall_cost: null
    speedup_after: null
    speedup_cost: null
    max_alpha_step: null
falls:  # fall-window data beside the base dataset (cart.data.generation.generate_fall_data); 0 samples: off
  samples: 0  # labelled samples from the decisions just before the nominal command falls
  window: 4  # decisions labelled per fall, ending with the one during which it falls
  difficulty_range: [0.6, 0.9]  # where the nominal command falls often
  max_decisions: 100  # per episode: whole courses, so a fall late in a course counts too
selection:  # the do-no-harm margin, chosen on validation courses after training (cart.eval.margin)
  margins: []  # J units, e.g. [0.0, 0.02, 0.05, 0.1]; empty: margin 0 (needs model.loss.gain_weight > 0)
  trials: 4  # per margin and scenario (the scenarios of eval: eval.terrains x eval.difficulties)
final_eval: true  # end with python -m cart.evaluate of the saved model (eval.*), report in <run>/evaluation

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/train/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  launcher:
    n_jobs: 2  # this machine's cores; each job also trains on CPU threads
  callbacks:
    sweep_summary:  # multirun: sweep_summary.csv/.md across the runs (cart.experiments.sweep_summary)
      _target_: cart.experiments.sweep_summary.SweepSummary
