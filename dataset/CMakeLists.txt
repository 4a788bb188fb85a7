# celestim_dataset: see docs/architecture.md
