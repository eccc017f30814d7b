# sim_bridge: see docs/architecture.md
