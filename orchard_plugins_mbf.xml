<!-- move_base_flex: the same classes through mbf_costmap_core (built where mbf_costmap_core is found) -->
<class_libraries>
  <library path="lib/liborchard_global_planner">
    <class name="orchard_plugins/ImprovedAStarPlanner" type="orchard_plugins::ImprovedAStarPlanner"
           base_class_type="mbf_costmap_core::CostmapPlanner">
      <description>Improved A* global planner (see orchard_plugins_global.xml).</description>
    </class>
  </library>
  <library path="lib/liborchard_local_planner">
    <class name="orchard_plugins/ImprovedDWAPlanner" type="orchard_plugins::ImprovedDWAPlanner"
           base_class_type="mbf_costmap_core::CostmapController">
      <description>Improved DWA local planner (see orchard_plugins_local.xml).</description>
    </class>
  </library>
</class_libraries>
