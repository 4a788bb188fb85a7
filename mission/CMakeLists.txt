# celestim_mission: see docs/architecture.md
