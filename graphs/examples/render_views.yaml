name: render_views
description: >
  Two tools held front, shown to the simulated depth camera from the five exploration views;
  writes the depth frames (16-bit PNG, millimetres) and colour frames into the run directory.
params:
  tools: {default: [rake2, hook5], doc: built-in tool names}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: [0]}}
  camera: {type: sim_camera_views}
  depth: {type: image_file_sink, params: {directory: depth, prefix: depth_}}
  color: {type: image_file_sink, params: {directory: color, prefix: color_}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.depth, to: depth.image}
  - {from: camera.color, to: color.image}
