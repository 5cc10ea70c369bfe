name: split_processes
description: >
  omsegi_features.yaml split over three processes: `affordflow run` starts `features` and
  `augment` as child processes and runs the rest (process main) itself. Every edge between
  processes becomes a DDS topic (clouds as sensor_msgs/PointCloud2, tables as
  affordflow_msgs/Record) on the run's --dds-domain; the outputs are byte-identical to the run in
  one process (--set features_at=main --set augment_at=main).
params:
  clouds: {default: data, doc: "file or directory of .pcd/.ply tool clouds (hand frame, metres)"}
  preset: {default: BALAN, doc: "OMS-EGI preset: BALAN (296), OCCUP (293) or EGI (216)"}
  seed: {default: 0, doc: "augmentation seed"}
  features_at: {default: features, doc: "process of normals and OMS-EGI"}
  augment_at: {default: augment, doc: "process of the augmentation"}
nodes:
  load:
    type: cloud_file_source
    params: {path: "${clouds}", frame: hand}
  normals:
    type: estimate_normals
    process: "${features_at}"
  omsegi:
    type: omsegi
    params: {preset: "${preset}"}
    process: "${features_at}"
  rows: {type: feature_to_record, process: "${features_at}"}
  augment:
    type: omsegi_augment
    params: {preset: "${preset}", seed: "${seed}"}
    process: "${augment_at}"
  augmented_rows: {type: feature_to_record, process: "${augment_at}"}
  save:
    type: cloud_file_sink
    params: {directory: with_normals, format: pcd}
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
  - {from: load.cloud, to: normals.in}             # main -> features: PointCloud
  - {from: normals.out, to: omsegi.cloud}
  - {from: normals.out, to: augment.cloud}         # features -> augment: PointCloud
  - {from: normals.out, to: save.cloud}            # features -> main (the same topic)
  - {from: normals.stats, to: normal_stats.record} # features -> main: Record
  - {from: omsegi.features, to: rows.features}
  - {from: augment.features, to: augmented_rows.features}
  - {from: rows.record, to: table.record}          # features -> main: Record
  - {from: augmented_rows.record, to: augmented_table.record}  # augment -> main: Record
