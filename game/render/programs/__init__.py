"""The game's shader programs: one module per material, each a vertex and a fragment kernel."""
