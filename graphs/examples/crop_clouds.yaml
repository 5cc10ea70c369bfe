name: crop_clouds
description: >
  Reads tool clouds in the hand frame, keeps the thesis's crop box (thesis 4.3), writes the
  cropped clouds and a table of per-cloud statistics into the run directory.
params:
  clouds: {default: data, doc: "file or directory of .pcd/.ply clouds (relative to this file)"}
  box_min: {default: [0.0, -0.3, -0.15], doc: "crop box minimum corner [x, y, z], metres, hand frame"}
  box_max: {default: [0.35, 0.0, 0.15], doc: "crop box maximum corner [x, y, z], metres, hand frame"}
nodes:
  load:
    type: cloud_file_source
    params: {path: "${clouds}", frame: hand}
  crop:
    type: crop_box
    params: {min: "${box_min}", max: "${box_max}"}
  save:
    type: cloud_file_sink
    params: {directory: cropped, format: pcd}
  stats:
    type: cloud_stats
  table:
    type: csv_sink
    params: {path: stats.csv}
edges:
  - {from: load.cloud, to: crop.in}
  - {from: crop.out, to: save.cloud}
  - {from: crop.out, to: stats.in}
  - {from: stats.stats, to: table.record}
