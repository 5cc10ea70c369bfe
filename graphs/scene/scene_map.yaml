name: scene_map
description: >
  The scene map against the simulator's truth (thesis 7: what lies on the table, and where):
  seeded table-cleaning scenes of 3-6 cubes, boxes and cylinders, each seen by the head camera
  looking at the table's left, middle and right; octomap_fuse fuses each scene's frames into a
  new OctoMap, octomap_objects finds the objects in it, and scene_map_report matches the last
  frame's objects with the true ones. Writes scene_map.json, scene_map.md, objects.csv (every
  frame's objects), truth.csv and map.bt (the last scene's map, for octovis).
params:
  scenes: {default: 50, doc: number of scenes}
  seed: {default: 1, doc: seed of the scenes and the depth noise}
  resolution: {default: 0.01, doc: "voxel edge, metres"}
  pixel_stride: {default: 5, doc: every n-th pixel is fused}
nodes:
  scenes: {type: sim_table_views, params: {scenes: "${scenes}", seed: "${seed}"}}
  fuse: {type: octomap_fuse, params: {resolution: "${resolution}", pixel_stride: "${pixel_stride}", per_group: true, save: map.bt}}
  objects: {type: octomap_objects, params: {resolution: "${resolution}"}}
  report: {type: scene_map_report}
  found: {type: csv_sink, params: {path: objects.csv}}
  truth: {type: csv_sink, params: {path: truth.csv}}
edges:
  - {from: scenes.view, to: fuse.view}
  - {from: fuse.occupied, to: objects.occupied}
  - {from: scenes.truth, to: report.truth}
  - {from: objects.objects, to: report.objects}
  - {from: fuse.stats, to: report.frames}
  - {from: objects.objects, to: found.record}
  - {from: scenes.truth, to: truth.record}
