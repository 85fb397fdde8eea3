<!-- move_base: base_global_planner: orchard_plugins/ImprovedAStarPlanner -->
<library path="lib/liborchard_global_planner">
  <class name="orchard_plugins/ImprovedAStarPlanner" type="orchard_plugins::ImprovedAStarPlanner"
         base_class_type="nav_core::BaseGlobalPlanner">
    <description>
      Improved A* (Xu et al., eq. 5-7): f = l1 g + l2 h + l3 P with the exponential safety-distance
      penalty P = exp(a (r_safe - d)), Bezier corner smoothing and a clearance re-check.
    </description>
  </class>
</library>
