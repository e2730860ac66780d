# python train.py fit --config data/surrogate.yaml
# (after: torchrotor generate data/design_spaces/turbine_generator.toml --samples 4096 --out runs/tg)
# 900 epochs on 4096 geometries: 7-25 minutes on 2 CPU cores (docs/surrogate.md)
seed_everything: 0
trainer:
  accelerator: cpu
  deterministic: true
  max_epochs: 900
  log_every_n_steps: 10
  enable_progress_bar: true
  logger:
    class_path: lightning.pytorch.loggers.CSVLogger
    init_args:
      save_dir: runs/surrogate
      name: logs
checkpoint:
  dirpath: runs/surrogate
  filename: best
early_stopping:
  patience: 150
model:
  hidden: 192
  layers: 4
  lr: 0.003
  weight_decay: 1.0e-6
data:
  data_dir: runs/tg
  n_modes: 10
  batch_size: 1024
  val_fraction: 0.1
  test_fraction: 0.1
  seed: 0
