name: omsegi_features
description: >
  Reads tool clouds in the hand frame, estimates their normals once (k = 20, towards the hand),
  and tabulates their OMS-EGI vectors plus 30 jittered augmentation samples per tool-pose
  (+/-3 deg, seeded), as the thesis's training data. Outputs land in the run directory.
params:
  clouds: {default: data, doc: "file or directory of .pcd/.ply tool clouds (hand frame, metres)"}
  preset: {default: BALAN, doc: "OMS-EGI preset: BALAN (296), OCCUP (293) or EGI (216)"}
  seed: {default: 0, doc: "augmentation seed (with each cloud's timestamp it fixes the rotations)"}
nodes:
  load:
    type: cloud_file_source
    params: {path: "${clouds}", frame: hand}
  normals:
    type: estimate_normals
  omsegi:
    type: omsegi
    params: {preset: "${preset}"}
  augment:
    type: omsegi_augment
    params: {preset: "${preset}", seed: "${seed}"}
  rows: {type: feature_to_record}
  augmented_rows: {type: feature_to_record}
  table:
    type: csv_sink
    params: {path: omsegi.csv}
  augmented_table:
    type: csv_sink
    params: {path: omsegi_augmented.csv}
  normal_stats:
    type: csv_sink
    params: {path: normals.csv}
edges:
  - {from: load.cloud, to: normals.in}
  - {from: normals.out, to: omsegi.cloud}
  - {from: normals.out, to: augment.cloud}
  - {from: normals.stats, to: normal_stats.record}
  - {from: omsegi.features, to: rows.features}
  - {from: augment.features, to: augmented_rows.features}
  - {from: rows.record, to: table.record}
  - {from: augmented_rows.record, to: augmented_table.record}
