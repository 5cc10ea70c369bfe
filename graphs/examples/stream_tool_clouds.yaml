name: stream_tool_clouds
description: >
  Streams the oriented models of a few tools (hand frame, with normals) as ROS 2
  sensor_msgs/PointCloud2 on /affordflow/tool_cloud (DDS topic rt/affordflow/tool_cloud). Watch
  it with `affordflow topics echo /affordflow/tool_cloud` or any ROS 2 / Fast DDS subscriber on
  the same domain. Reliable, keep-last 10, transient-local: a subscriber that starts while the
  graph lingers still gets the clouds.
params:
  tools: {default: [rake2, hook5, stick1], doc: built-in tool names}
  domain: {default: -1, doc: "DDS domain id (-1: AFFORDFLOW_DDS_DOMAIN or 0)"}
  subscribers: {default: 0, doc: wait for this many subscribers before the first cloud}
  linger_s: {default: 2.0, doc: keep publishing state this long after the last cloud}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: [0]}}
  publish:
    type: dds_publish
    params:
      topic: /affordflow/tool_cloud
      type: PointCloud
      reliability: reliable
      history: keep_last
      depth: 10
      durability: transient_local
      domain: "${domain}"
      wait_for_subscribers: "${subscribers}"
      linger_s: "${linger_s}"
edges:
  - {from: poses.oriented, to: publish.in}
