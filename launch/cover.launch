<!-- The weeding job: orchard_cover_node drives a coverage route (written by
     orchard-nav cover MAP.yaml, option out DIR: DIR/route.json) through the
     move_base action (move_base, or orchard_nav_node from sim.launch / move_base_sim.launch),
     one goal to each pass's entry and one to its exit. Publishes ~route (latched Path), ~tool
     (Bool) and /diagnostics; progress persists in progress_file and a restart resumes. At
     the end it patches the spans the tool missed, from the rows' other sides. -->
<launch>
  <arg name="route_file" doc="route.json written by orchard-nav cover"/>
  <arg name="progress_file" default="$(env HOME)/.ros/orchard_cover_progress.json"
       doc="persisted job progress (a restart resumes from it)"/>
  <arg name="action" default="move_base" doc="move_base action server"/>
  <arg name="frame_id" default="map"/>
  <arg name="server_timeout" default="30.0" doc="[s] wait for the action server"/>
  <arg name="goal_timeout" default="0.0" doc="[s] cancel a goal after this long (0: never)"/>
  <arg name="patch_missed" default="true" doc="at the end, patch the spans missed from the rows' other sides"/>
  <arg name="patch_min_length" default="0.2" doc="[m] shorter missed spans are not patched"/>
  <node clear_params="true" pkg="orchard_plugins" type="orchard_cover_node" name="orchard_cover_node" output="screen" required="true">
    <param name="route_file" value="$(arg route_file)"/>
    <param name="progress_file" value="$(arg progress_file)"/>
    <param name="action" value="$(arg action)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="server_timeout" value="$(arg server_timeout)"/>
    <param name="goal_timeout" value="$(arg goal_timeout)"/>
    <param name="patch_missed" value="$(arg patch_missed)"/>
    <param name="patch_min_length" value="$(arg patch_min_length)"/>
  </node>
</launch>
