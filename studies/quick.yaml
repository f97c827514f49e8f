# The YAML twin of quick.toml: the same study, so the same case ids.
name: quick
base:
  name: quick
  specimen:
    mesh: B0
  grid:
    preset: G2
  loading:
    end_time: 150.0e-6  # s, the paper's full time
  time:
    dt: auto
  output:
    history_interval: 1.0e-7   # s
    snapshots: 0
sweep:
  contact.points: [faces, material_points]
  specimen.mesh: [B0, B1]
