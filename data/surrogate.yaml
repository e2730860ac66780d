# python train.py fit --config data/surrogate.yaml
# (after: torchrotor generate data/design_spaces/turbine_generator.toml --samples 8192 --shard-size 32 --workers 2 --out runs/tg)
# writes runs/surrogate/{best.ckpt, surrogate.pt, logs/} (docs/surrogate.md: how long, on which machine)
seed_everything: 0
threads: 1
trainer:
  accelerator: cpu
  deterministic: true
  max_epochs: 400
  log_every_n_steps: 10
  enable_progress_bar: true
checkpoint:
  dirpath: runs/surrogate
  filename: best
early_stopping:
  patience: 60
model:
  hidden: 128
  layers: 3
  members: 4
  lr: 0.003
  weight_decay: 1.0e-6
data:
  data_dir: runs/tg
  n_per_whirl: 5
  batch_size: 1024
  val_fraction: 0.1
  test_fraction: 0.1
  seed: 0
