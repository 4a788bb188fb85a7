# celestim_hil: see docs/architecture.md
