# Process placement: an edge between processes whose type has no DDS codec (ToolPose), a bad
# process name, and a process given as a list.
params:
  where: "3d"
nodes:
  poses: {type: sim_tool_poses, params: {tools: [rake2], phis: [0]}}
  views: {type: sim_camera_views, process: camera}
  depth: {type: image_file_sink, params: {directory: depth}, process: camera}
  save: {type: cloud_file_sink, params: {directory: clouds}, process: "${where}"}
  stats: {type: cloud_stats, process: [a, b]}
  table: {type: csv_sink, params: {path: stats.csv}, process: tables}
edges:
  - {from: poses.pose, to: views.pose}
  - {from: views.depth, to: depth.image}
  - {from: poses.oriented, to: save.cloud}
  - {from: poses.oriented, to: stats.in}
  - {from: stats.stats, to: table.record}
