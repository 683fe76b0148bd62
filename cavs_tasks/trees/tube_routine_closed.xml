<?xml version="1.0" encoding="UTF-8"?>
<!--
  The tube routine of Sec. V-C closed on the robot's own streams, for tubes it
  does not know (issue 13): grasp, slide, wrap, slide, hook, release, as in
  tube_routine.xml, with these leaves in place of the open-loop ones:

  - TareWrist zeroes the wrist with nothing held (its bias on the blackboard).
  - OpenFingers opens wide and CentreOnTube feels the tube with both fingers
    and centres the tool on it: a tube laid a few degrees off about pin A lies
    10 mm or more to one side at the grasp point.
  - Each LC slide is a SlideUntil that fails, with the wrist's reason, when the
    tared pull reaches 1.6 N (until="pull_above"): the grip drags the tube
    instead of sliding along it. An LC grip slides at its capacity, 0.94 N on
    the nominal CAVS and 1.4 N at the band's most (LC friction x1.3, force
    x1.1), so a good slide stays below 1.6 N wherever it began; an SC grip
    holds the tube until it is stretched toward the SC capacity (2.15 N
    nominal), and hook A (4 N) still holds. A level, not a change: the slide
    to the hook begins at the wrap's tension, and an SC grip there adds
    little to it but is already above 1.6 N.
  - The lift is guarded by a PullReaction: as the pull nears half the SC
    capacity the tree assumes, the SC target rises toward r_img 1.06, below
    the overload warning. The wrap and the hook hold at 1.063 from the start:
    the default band's safe squeeze (1.0639, `cavs-tasks band`), rounded down.
  - Before the wrap, Prestretch stretches the held tube by feel to the strain
    the whole tube needs to hook (10 %), or to where the grip starts to slip,
    and the wrap keeps the strain it measured: the piece laid on the cylinder
    keeps it (capstan friction), so the hook's piece needs no more than the
    uniform tension. HookWithSearch places hook B with that measured strain.
  - HookWithSearch lowers hook B, tugs to check it seated, and on a miss
    raises it and tries again along the tube (1.5 mm apart) and to either side
    (at most 15 tries, each reported).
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
      <SubTree ID="SlideToWrap" name="SlideToWrap" _autoremap="true"/>
      <SubTree ID="Wrap" name="Wrap" _autoremap="true"/>
      <SubTree ID="SlideToHook" name="SlideToHook" _autoremap="true"/>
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

  <!-- Step 2: slide in LC to the wrapping position, 20 mm from the hook and 8 mm
       more (short_of_m), unless the wrist feels the tube dragged. The 8 mm are
       the tail the wrap spends: after the wrap, the LC slide lets the held piece
       relax from the wrap's strain to the LC grip's, and that much tube runs
       through the fingers toward hook B, 0.15 m x (10 % - 4.7 %) = 8 mm on the
       nominal tube. -->
  <BehaviorTree ID="SlideToWrap">
    <Sequence name="SlideToWrap">
      <SetFrictionMode name="SetMode" mode="LC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedSlide">
        <SlideUntil name="Slide" grip_point="wrap" short_of_m="0.008"
                    until="pull_above" threshold="1.6"
                    bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"
                    on_felt="fail"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 3: wrap the tube round the cylinder while holding it in SC, at the
       hook's squeeze, so the grip's limit is the hook's. First stretch the tube
       by feel to the strain the whole tube needs (10 %: 9.0 % on the nominal
       plate, 9.5 % at the band's worst pin B and hook tolerance), or until the
       grip slips, and wrap at the strain measured. -->
  <BehaviorTree ID="Wrap">
    <Sequence name="Wrap">
      <SetFrictionMode name="SetMode" mode="SC" r_target="1.063"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedStretch">
        <Prestretch name="Stretch" bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"
                    target_strain="0.10" max_pull="3.0" strain="{anchor_strain}"
                    axial_stiffness_n="{tube_ea}"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
      <Guarded name="GuardedWrap">
        <WrapAroundCylinder name="WrapTube" strain="{anchor_strain}"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 4: slide in LC to around the hook, the tube kept on the cylinder, unless
       the wrist feels the tube dragged. The hook point is placed on the tube with
       the anchor's measured strain and the held piece's, read before the slide
       (the pull over the measured EA), so the tail left for the hook is the
       plan's 8 mm whatever the tube. -->
  <BehaviorTree ID="SlideToHook">
    <Sequence name="SlideToHook">
      <SetFrictionMode name="SetMode" mode="LC"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedSlide">
        <SlideUntil name="Slide" grip_point="hook" until="pull_above" threshold="1.6"
                    bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"
                    anchor_strain="{anchor_strain}" axial_stiffness_n="{tube_ea}"
                    on_felt="fail"/>
        <FrictionModeGuard name="GuardMode"/>
      </Guarded>
    </Sequence>
  </BehaviorTree>

  <!-- Step 5: hold in SC at the largest safe squeeze, r_img 1.063, and put the hook
       on the pin, stretching the tube, checking by a tug and searching on a miss. The
       hook is the routine's largest pull: the plan stretches the tube to 2.2 N
       (nominal EA times the hook strain), past the nominal grip's 2.15 N at r_img
       1.00, and a pull reaction would lag a stretch that rises at 2-3 N/s.
       1.063 is the default band's safe squeeze, 1.0639, rounded down: a CAVS at
       the band's corner (SC reference 3 % high, force x1.1) reaches the 2.0 N
       overload at a reading of 1.0639, and the loop settles onto a target from
       below (the largest force at that corner over whole runs of 12 drawn worlds:
       1.95-1.99 N; at 1.07, 2.00-2.04 N, overloads:
       benchmarks/bench_overload_corner.py). For
       another band, put its safe squeeze here: `cavs-tasks band` prints it for a
       band file.
       The search steps 1.5 mm along the tube, not the leaf's 2 mm: on soft tubes
       (EA about 16 N, seeds 35 and 76 of the default band) tries 2 mm apart in the
       tool's offset put hook B up to 4.1 mm apart when moving outward (1.2-1.3 mm
       inward), wider than the 3.4-3.5 mm window of those draws' tolerances, so
       the search stepped over the pin; the cause in the simulator was not traced.
       With 1.5 mm, 15 tries cover 3 mm either side of the re-centred plan. -->
  <BehaviorTree ID="Hook">
    <Sequence name="Hook">
      <SetFrictionMode name="SetMode" mode="SC" r_target="1.063"/>
      <WaitForFrictionMode name="WaitMode"/>
      <Guarded name="GuardedHook">
        <HookWithSearch name="HookTube" bias_x="{wrist_bias_x}" bias_y="{wrist_bias_y}"
                        anchor_strain="{anchor_strain}" axial_stiffness_n="{tube_ea}"
                        search_step="0.0015"/>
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
