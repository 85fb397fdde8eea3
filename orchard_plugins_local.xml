<!-- move_base: base_local_planner: orchard_plugins/ImprovedDWAPlanner -->
<library path="lib/liborchard_local_planner">
  <class name="orchard_plugins/ImprovedDWAPlanner" type="orchard_plugins::ImprovedDWAPlanner"
         base_class_type="nav_core::BaseLocalPlanner">
    <description>
      Improved DWA (Xu et al., eq. 8-10): dynamic-window sampling with path-tangent alignment,
      conflict-cone and lateral-threat braking, escape window expansion; returns false when the
      lateral-error re-plan trigger fires so that move_base re-plans.
    </description>
  </class>
</library>
