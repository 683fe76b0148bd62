<?xml version="1.0" encoding="UTF-8"?>
<!--
  The tube routine of Sec. V-C closed on the robot's own streams, for tubes it
  does not know (issue 13): grasp, slide, wrap, slide, hook, release, as in
  tube_routine.xml, with these leaves in place of the open-loop ones:

  - TareWrist zeroes the wrist with nothing held (its bias on the blackboard).
  - OpenFingers opens wide and CentreOnTube feels the tube with both fingers
    and centres the tool on it: a tube laid a few degrees off about pin A lies
    10 mm or more to one side at the grasp point.
  - Each LC slide is a SlideUntil that fails, with the wrist's reason, if the
    pull rises by 1.6 N (the grip drags the tube instead of sliding along it).
    An LC slide raises the pull by at most its grip's capacity: 0.94 N on the
    nominal CAVS, 1.4 N at the band's most (LC friction x1.3, force x1.1), so
    0.5 N (tube_routine_sensed.xml) stops 4 % of the band's good slides. An SC
    grip drags the tube and stretches it at EA / L, about 130 N/m: 1.6 N more
    within 12 mm, and hook A (4 N) still holds. The slide to the hook starts
    right after the wrap's SC grip lets go to LC: the tube has just slipped
    until its pull is the LC grip's capacity, so the LC slide adds only its
    drag's wobble (under 0.16 N), while an SC grip drags the tube over that
    slide's 7 mm by about 0.9 N: there the threshold is 0.5 N.
  - The lift and the wrap are guarded by a PullReaction: as the pull nears
    half the SC capacity the tree assumes, the SC target rises toward r_img
    1.06, below the overload warning. The hook holds at 1.06 from the start
    (see step 5).
  - HookWithSearch lowers hook B, tugs to check it seated, and on a miss
    raises it and tries again along the tube (at most 9 tries, each reported).
    A hook that never seats fails the tree with the tube still held: it is
    never released on a miss.

  Every condition comes from r_img, the finger positions, the wrist wrench and
  the arm pose; none from the simulator or the planner's knowledge of where
  the tube really is. Subtrees that read the wrist's bias share the parent's
  blackboard (_autoremap).
-->
<root BTCPP_format="4" main_tree_to_execute="TubeRoutineClosed"
      goal="tube-routine"
      summary="the tube routine closed on the sensors: centre on the tube by touch, slides that stop on a drag, pull reaction, hook with a tug check and a bounded search">

  <BehaviorTree ID="TubeRoutineClosed">
    <Sequence name="TubeRoutineClosed">
      <SubTree ID="Grasp" name="Grasp" _autoremap="true"/>
      <SubTree ID="SlideToWrap" name="SlideToWrap"/>
      <SubTree ID="Wrap" name="Wrap" _autoremap="true"/>
      <SubTree ID="SlideToHook" name="SlideToHook"/>
      <SubTree ID="Hook" name="Hook" _autoremap="true"/>
      <SubTree ID="Release" name="Release"/>
    </Sequence>
  </BehaviorTree>

  <!-- Step 1: grasp the tube in SC and lift it off the plate. -->
  <BehaviorTree ID="Grasp">
    <Sequence name="Grasp">
      <MoveTo name="ToPregrasp" target="pregrasp"/>
      <TareWrist name="Tare" bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"/>
      <OpenFingers name="OpenWide" opening="0.020"/>
      <MoveTo name="ToGrasp" target="grasp"/>
      <CentreOnTube name="Centre"/>
      <SetFrictionMode name="SetMode" mode="SC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedLift">
        <MoveTo name="Lift" target="lift"/>
        <FrictionModeGuard name="GuardMode"/>
        <PullReaction name="Squeeze" bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 2: slide in LC to the wrapping position, 20 mm from the hook, unless the
       wrist feels the tube dragged. -->
  <BehaviorTree ID="SlideToWrap">
    <Sequence name="SlideToWrap">
      <SetFrictionMode name="SetMode" mode="LC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedSlide">
        <SlideUntil name="Slide" grip_point="wrap" until="pull_rise" threshold="1.6"
                    on_felt="fail"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 3: wrap the tube round the cylinder while holding it in SC. -->
  <BehaviorTree ID="Wrap">
    <Sequence name="Wrap">
      <SetFrictionMode name="SetMode" mode="SC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedWrap">
        <WrapAroundCylinder name="WrapTube"/>
        <FrictionModeGuard name="GuardMode"/>
        <PullReaction name="Squeeze" bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 4: slide in LC to around the hook, the tube kept on the cylinder, unless
       the wrist feels the tube dragged. -->
  <BehaviorTree ID="SlideToHook">
    <Sequence name="SlideToHook">
      <SetFrictionMode name="SetMode" mode="LC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedSlide">
        <SlideUntil name="Slide" grip_point="hook" until="pull_rise" threshold="0.5"
                    on_felt="fail"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 5: hold in SC at the largest safe squeeze, r_img 1.06, and put the hook on
       the pin, stretching the tube, checking by a tug and searching on a miss. The
       hook is the routine's largest pull: the plan stretches the tube to 2.2 N
       (nominal EA times the hook strain), past the nominal grip's 2.15 N at r_img
       1.00, and a pull reaction would lag a stretch that rises at 2-3 N/s. -->
  <BehaviorTree ID="Hook">
    <Sequence name="Hook">
      <SetFrictionMode name="SetMode" mode="SC" r_target="1.06"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedHook">
        <HookWithSearch name="HookTube" bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Afterwards: LC, to slide the fingertips off the tube, and retreat. -->
  <BehaviorTree ID="Release">
    <Sequence name="Release">
      <SetFrictionMode name="SetMode" mode="LC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Release name="SlideOff"/>
      <Retreat name="Retreat" target="home"/>
    </Sequence>
  </BehaviorTree>

</root>
