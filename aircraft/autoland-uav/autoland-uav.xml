<?xml version="1.0"?>
<!--
  autoland-uav: a ~30 kg electric tactical fixed-wing UAV for the autoland simulator.

  WRITTEN BY derive.py (beside this file) - edit the numbers there and re-run it.
  Every coefficient below states its source.  Abbreviations:
    LL      Prandtl lifting line (Glauert series, 60 terms) on this wing, in derive.py;
    DATCOM  USAF Stability and Control DATCOM methods as summarised by Raymer
            ("Aircraft Design: A Conceptual Approach", 5th ed., ch. 12 and 16) and
            Etkin and Reid ("Dynamics of Flight", 3rd ed., ch. 5);
    B+M     Beard & McLain, "Small Unmanned Aircraft" (2012), App. E Aerosonde data, used as
            a plausibility check for a small UAV;
    c172x   the bundled JSBSim c172x model (same sign conventions, used as a cross-check).

  Sign conventions (identical to c172x, checked in JSBSim):
    fcs/aileron-cmd-norm  > 0  -> left surfaces trailing edge down, right up -> p > 0 (roll right)
    fcs/elevator-cmd-norm > 0  -> trailing edge down -> nose DOWN (q < 0)
    fcs/rudder-cmd-norm   > 0  -> trailing edge left  -> nose LEFT (r < 0)
    JSBSim's trim (simulation/do_simple_trim) writes the elevator into fcs/pitch-trim-cmd-norm,
    the aileron into fcs/aileron-cmd-norm and the rudder into fcs/rudder-cmd-norm.

  Frames: structural x aft from the propeller plane, y right, z up from the thrust line
  (fuselage axis), metres.  AERORP = CG = VRP, so all moment coefficients are about the CG.
-->
<fdm_config name="autoland-uav" version="2.0" release="ALPHA"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>autoland project</author>
    <filecreationdate>2025-01-01</filecreationdate>
    <version>0.1</version>
    <description>Small tactical fixed-wing UAV: 30.1 kg, 3.3 m span, tricycle gear,
      plain flaps, two-section ailerons, electric tractor propeller.</description>
    <note>Engineering estimate from textbook methods; not flight-test data.</note>
  </fileheader>

  <metrics>
    <!-- rectangular wing: b = 3.3 m, c = 0.3636 m, S = b c, aspect ratio 9.08 -->
    <wingarea unit="M2"> 1.1999 </wingarea>
    <wingspan unit="M"> 3.300 </wingspan>
    <chord unit="M"> 0.3636 </chord>
    <!-- tail volume V_H = 0.5 (Raymer table 6.4), span 0.810 m x chord 0.18 m -->
    <htailarea unit="M2"> 0.1458 </htailarea>
    <htailarm unit="M"> 1.496 </htailarm>
    <!-- fin volume V_V = 0.04 (Raymer table 6.4), height 0.4 m -->
    <vtailarea unit="M2"> 0.1065 </vtailarea>
    <vtailarm unit="M"> 1.487 </vtailarm>
    <location name="AERORP" unit="M">
      <x> 0.9091 </x> <y> 0.0 </y> <z> 0.0030 </z>
    </location>
    <!-- EYEPOINT: the nose gimbal (camera) position -->
    <location name="EYEPOINT" unit="M">
      <x> 0.38 </x> <y> 0.0 </y> <z> -0.10 </z>
    </location>
    <location name="VRP" unit="M">
      <x> 0.9091 </x> <y> 0.0 </y> <z> 0.0030 </z>
    </location>
  </metrics>

  <mass_balance>
    <!-- Component build-up in derive.py (mass_items): propeller, motor, ESC, nose gear,
         payload gimbal, battery, avionics, fuselage shell, wing, main gear, boom, tails,
         harness.  Total 30.05 kg, CG at 30 % MAC (battery station
         x = 0.867 m sets it).  Roskam radii of gyration (Airplane Design V)
         for a single-engine propeller aircraft give Ixx ~ 5.1, Iyy ~ 7, Izz ~ 10 kg m2
         at this size: the build-up agrees within ~20 %.  Ixz: body-axis product from the
         build-up (small, the wing and tails are close to the x axis). -->
    <ixx unit="KG*M2"> 5.404 </ixx>
    <iyy unit="KG*M2"> 7.729 </iyy>
    <izz unit="KG*M2"> 12.196 </izz>
    <ixz unit="KG*M2"> 0.4622 </ixz>
    <emptywt unit="KG"> 30.050 </emptywt>
    <location name="CG" unit="M">
      <x> 0.9091 </x> <y> 0.0 </y> <z> 0.0030 </z>
    </location>
  </mass_balance>

  <ground_reactions>
    <!-- Indexing as c172x: [0] nose, [1] left main, [2] right main (BOGEY),
         [3] tail bumper, [4] left wing tip, [5] right wing tip (STRUCTURE).
         Wheel contacts 0.42 m below the CG with the struts extended.  Static loads:
         nose 48 N (16 %), each main 123 N.  Springs sized
         for ~2.3 cm static compression on the mains and ~1 cm on the nose (stiff nose leg
         against nose-over under braking).  Main damping: zeta 0.55 of the heave mode
         (wn = 18.9 rad/s) in compression, 1.6 in rebound so that a 1 m/s touchdown
         does not bounce.  Friction: small hard wheels on a paved runway - rolling 0.03
         (Raymer table 17.1: 0.03-0.05 for concrete/hard turf), static 0.6 (acts as the
         maximum braking coefficient with brakes at 1), dynamic 0.5.
         Geometry: tip-back angle 17 deg,
         tail-strike pitch ~16
         deg, wing-tip strike bank ~29 deg,
         propeller tip clearance ~0.09 m (not a contact). -->
    <contact type="BOGEY" name="NOSE_GEAR">
      <location unit="M"> <x> 0.240 </x> <y> 0.0 </y> <z> -0.4170 </z> </location>
      <static_friction> 0.6 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> 4794 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 249 </damping_coeff>
      <damping_coeff_rebound unit="N/M/SEC"> 499 </damping_coeff_rebound>
      <max_steer unit="DEG"> 20.0 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="LEFT_MAIN">
      <location unit="M"> <x> 1.0391 </x> <y> -0.380 </y> <z> -0.4170 </z> </location>
      <static_friction> 0.6 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> 5364 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 312 </damping_coeff>
      <damping_coeff_rebound unit="N/M/SEC"> 908 </damping_coeff_rebound>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> LEFT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="RIGHT_MAIN">
      <location unit="M"> <x> 1.0391 </x> <y> 0.380 </y> <z> -0.4170 </z> </location>
      <static_friction> 0.6 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> 5364 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 312 </damping_coeff>
      <damping_coeff_rebound unit="N/M/SEC"> 908 </damping_coeff_rebound>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> RIGHT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="STRUCTURE" name="TAIL_BUMPER">
      <location unit="M"> <x> 2.300 </x> <y> 0.0 </y> <z> -0.050 </z> </location>
      <static_friction> 0.3 </static_friction>
      <dynamic_friction> 0.3 </dynamic_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1000 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_WING_TIP">
      <location unit="M"> <x> 0.891 </x> <y> -1.650 </y> <z> 0.274 </z> </location>
      <static_friction> 0.3 </static_friction>
      <dynamic_friction> 0.3 </dynamic_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1000 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_WING_TIP">
      <location unit="M"> <x> 0.891 </x> <y> 1.650 </y> <z> 0.274 </z> </location>
      <static_friction> 0.3 </static_friction>
      <dynamic_friction> 0.3 </dynamic_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1000 </damping_coeff>
    </contact>
  </ground_reactions>

  <propulsion>
    <!-- Engine and propeller files are in Engines/ beside this file: JSBSim looks for engine
         files in <aircraft folder>/Engines before its engine path. -->
    <engine file="autoland-uav-motor">
      <thruster file="autoland-uav-prop">
        <location unit="M"> <x> 0.02 </x> <y> 0.0 </y> <z> 0.0030 </z> </location>
        <!-- thrust line through the CG height: no thrust pitching moment -->
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0.0 </p_factor>
      </thruster>
    </engine>
  </propulsion>

  <system name="autoland-interface">
    <!-- Rotational gust inputs written by the autoland simulator (rad/s, body axes): the
         angular velocity of the air mass (Dryden p_g, q_g, r_g).  JSBSim's own
         velocities/p,q,r-turb-rad_sec are read-only, so the damping terms below use the
         rates relative to the air: p_rel = p_aero - p_gust (same for q and r), where
         velocities/p-aero-rad_sec already removes JSBSim's internal turbulence rates. -->
    <property value="0.0"> autoland/gust-p-rad_sec </property>
    <property value="0.0"> autoland/gust-q-rad_sec </property>
    <property value="0.0"> autoland/gust-r-rad_sec </property>
    <!-- per-section roll commands, added to fcs/aileron-cmd-norm -->
    <property value="0.0"> fcs/aileron-inner-cmd-norm </property>
    <property value="0.0"> fcs/aileron-outer-cmd-norm </property>
    <channel name="relative body rates">
      <fcs_function name="aero/p-rel-rad_sec">
        <function>
          <difference>
            <property> velocities/p-aero-rad_sec </property>
            <property> autoland/gust-p-rad_sec </property>
          </difference>
        </function>
      </fcs_function>
      <fcs_function name="aero/q-rel-rad_sec">
        <function>
          <difference>
            <property> velocities/q-aero-rad_sec </property>
            <property> autoland/gust-q-rad_sec </property>
          </difference>
        </function>
      </fcs_function>
      <fcs_function name="aero/r-rel-rad_sec">
        <function>
          <difference>
            <property> velocities/r-aero-rad_sec </property>
            <property> autoland/gust-r-rad_sec </property>
          </difference>
        </function>
      </fcs_function>
    </channel>
  </system>

  <system name="autoland-contact-heights">
    <!-- Height above a flat runway of the STRUCTURE contact points [3] tail bumper, [4] left
         and [5] right wing tip, in metres, from the CG height and the Euler angles:
         h = h_cg - (-sin(theta) x_b + sin(phi) cos(theta) y_b + cos(phi) cos(theta) z_b),
         (x_b, y_b, z_b) the point in body axes (x fwd, y right, z down) from the CG.  A value
         <= 0 means the point touches (JSBSim binds gear/unit[i]/WOW for BOGEY contacts only).
         In Python the contact force is also available as
         fdm.get_ground_reactions().get_gear_unit(i).get_body_z_force(). -->
    <channel name="contact heights">
      <fcs_function name="autoland/contact/tail-bumper-agl-m">
        <function>
          <difference>
            <product> <property> position/h-agl-ft </property> <value> 0.3048 </value> </product>
            <sum>
              <product> <value> 1.3909 </value> <sin> <property> attitude/theta-rad </property> </sin> </product>
              <product> <value> 0.0000 </value> <sin> <property> attitude/phi-rad </property> </sin>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
              <product> <value> 0.0530 </value> <cos> <property> attitude/phi-rad </property> </cos>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
            </sum>
          </difference>
        </function>
      </fcs_function>
      <fcs_function name="autoland/contact/left-tip-agl-m">
        <function>
          <difference>
            <product> <property> position/h-agl-ft </property> <value> 0.3048 </value> </product>
            <sum>
              <product> <value> -0.0182 </value> <sin> <property> attitude/theta-rad </property> </sin> </product>
              <product> <value> -1.6500 </value> <sin> <property> attitude/phi-rad </property> </sin>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
              <product> <value> -0.2713 </value> <cos> <property> attitude/phi-rad </property> </cos>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
            </sum>
          </difference>
        </function>
      </fcs_function>
      <fcs_function name="autoland/contact/right-tip-agl-m">
        <function>
          <difference>
            <product> <property> position/h-agl-ft </property> <value> 0.3048 </value> </product>
            <sum>
              <product> <value> -0.0182 </value> <sin> <property> attitude/theta-rad </property> </sin> </product>
              <product> <value> 1.6500 </value> <sin> <property> attitude/phi-rad </property> </sin>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
              <product> <value> -0.2713 </value> <cos> <property> attitude/phi-rad </property> </cos>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
            </sum>
          </difference>
        </function>
      </fcs_function>
    </channel>
  </system>
  <flight_control name="autoland-uav FCS">
    <!-- Servo model for every surface: 1st-order lag 40 1/s (25 ms, digital UAV servo) and a
         rate limit of 5.2 rad/s (300 deg/s loaded), then the mechanical stop. -->
    <channel name="Pitch">
      <summer name="fcs/pitch-trim-sum">
        <input> fcs/elevator-cmd-norm </input>
        <input> fcs/pitch-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/elevator-control">
        <input> fcs/pitch-trim-sum </input>
        <range> <min> -25.0 </min> <max> 25.0 </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/elevator-actuator">
        <input> fcs/elevator-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> -0.4363 </min> <max> 0.4363 </max> </clipto>
        <output> fcs/elevator-pos-rad </output>
      </actuator>
      <aerosurface_scale name="fcs/elevator-pos-normalizer">
        <input> fcs/elevator-pos-rad </input>
        <domain> <min> -0.4363 </min> <max> 0.4363 </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/elevator-pos-norm </output>
      </aerosurface_scale>
    </channel>

    <channel name="Roll">
      <!-- Two aileron sections per wing.  Section command = clip(common + section, -1, 1);
           +1 -> left section trailing edge down 15 deg, right up. -->
      <summer name="fcs/aileron-inner-sum">
        <input> fcs/aileron-cmd-norm </input>
        <input> fcs/aileron-inner-cmd-norm </input>
        <input> fcs/roll-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/left-aileron-inner-control">
        <input> fcs/aileron-inner-sum </input>
        <range> <min> -15.0 </min> <max> 15.0 </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/left-aileron-inner-actuator">
        <input> fcs/left-aileron-inner-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> -0.2618 </min> <max> 0.2618 </max> </clipto>
        <output> fcs/left-aileron-inner-pos-rad </output>
      </actuator>
      <aerosurface_scale name="fcs/right-aileron-inner-control">
        <input> -fcs/aileron-inner-sum </input>
        <range> <min> -15.0 </min> <max> 15.0 </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/right-aileron-inner-actuator">
        <input> fcs/right-aileron-inner-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> -0.2618 </min> <max> 0.2618 </max> </clipto>
        <output> fcs/right-aileron-inner-pos-rad </output>
      </actuator>
      <summer name="fcs/aileron-inner-diff">
        <input> fcs/left-aileron-inner-pos-rad </input>
        <input> -fcs/right-aileron-inner-pos-rad </input>
      </summer>
      <pure_gain name="fcs/aileron-inner-pos-rad">
        <description> effective (antisymmetric) deflection of the inner pair, rad </description>
        <input> fcs/aileron-inner-diff </input>
        <gain> 0.5 </gain>
      </pure_gain>
      <aerosurface_scale name="fcs/aileron-inner-pos-normalizer">
        <input> fcs/aileron-inner-pos-rad </input>
        <domain> <min> -0.2618 </min> <max> 0.2618 </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/aileron-inner-pos-norm </output>
      </aerosurface_scale>
      <summer name="fcs/aileron-outer-sum">
        <input> fcs/aileron-cmd-norm </input>
        <input> fcs/aileron-outer-cmd-norm </input>
        <input> fcs/roll-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/left-aileron-outer-control">
        <input> fcs/aileron-outer-sum </input>
        <range> <min> -15.0 </min> <max> 15.0 </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/left-aileron-outer-actuator">
        <input> fcs/left-aileron-outer-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> -0.2618 </min> <max> 0.2618 </max> </clipto>
        <output> fcs/left-aileron-outer-pos-rad </output>
      </actuator>
      <aerosurface_scale name="fcs/right-aileron-outer-control">
        <input> -fcs/aileron-outer-sum </input>
        <range> <min> -15.0 </min> <max> 15.0 </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/right-aileron-outer-actuator">
        <input> fcs/right-aileron-outer-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> -0.2618 </min> <max> 0.2618 </max> </clipto>
        <output> fcs/right-aileron-outer-pos-rad </output>
      </actuator>
      <summer name="fcs/aileron-outer-diff">
        <input> fcs/left-aileron-outer-pos-rad </input>
        <input> -fcs/right-aileron-outer-pos-rad </input>
      </summer>
      <pure_gain name="fcs/aileron-outer-pos-rad">
        <description> effective (antisymmetric) deflection of the outer pair, rad </description>
        <input> fcs/aileron-outer-diff </input>
        <gain> 0.5 </gain>
      </pure_gain>
      <aerosurface_scale name="fcs/aileron-outer-pos-normalizer">
        <input> fcs/aileron-outer-pos-rad </input>
        <domain> <min> -0.2618 </min> <max> 0.2618 </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/aileron-outer-pos-norm </output>
      </aerosurface_scale>
      <summer name="fcs/left-aileron-sum-rad">
        <input> fcs/left-aileron-inner-pos-rad </input>
        <input> fcs/left-aileron-outer-pos-rad </input>
      </summer>
      <pure_gain name="fcs/left-aileron-mean-rad">
        <input> fcs/left-aileron-sum-rad </input>
        <gain> 0.5 </gain>
        <output> fcs/left-aileron-pos-rad </output>
      </pure_gain>
      <aerosurface_scale name="fcs/left-aileron-pos-normalizer">
        <input> fcs/left-aileron-pos-rad </input>
        <domain> <min> -0.2618 </min> <max> 0.2618 </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/left-aileron-pos-norm </output>
      </aerosurface_scale>
      <summer name="fcs/right-aileron-sum-rad">
        <input> fcs/right-aileron-inner-pos-rad </input>
        <input> fcs/right-aileron-outer-pos-rad </input>
      </summer>
      <pure_gain name="fcs/right-aileron-mean-rad">
        <input> fcs/right-aileron-sum-rad </input>
        <gain> 0.5 </gain>
        <output> fcs/right-aileron-pos-rad </output>
      </pure_gain>
      <aerosurface_scale name="fcs/right-aileron-pos-normalizer">
        <input> fcs/right-aileron-pos-rad </input>
        <domain> <min> -0.2618 </min> <max> 0.2618 </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/right-aileron-pos-norm </output>
      </aerosurface_scale>
      <summer name="fcs/effective-aileron-sum">
        <input> fcs/aileron-inner-pos-rad </input>
        <input> fcs/aileron-outer-pos-rad </input>
      </summer>
      <pure_gain name="fcs/effective-aileron-pos">
        <description> mean antisymmetric deflection of both sections, rad (as c172x) </description>
        <input> fcs/effective-aileron-sum </input>
        <gain> 0.5 </gain>
      </pure_gain>
    </channel>

    <channel name="Yaw">
      <summer name="fcs/yaw-trim-sum">
        <input> fcs/rudder-cmd-norm </input>
        <input> fcs/yaw-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/rudder-control">
        <input> fcs/yaw-trim-sum </input>
        <range> <min> -25.0 </min> <max> 25.0 </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/rudder-actuator">
        <input> fcs/rudder-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> -0.4363 </min> <max> 0.4363 </max> </clipto>
        <output> fcs/rudder-pos-rad </output>
      </actuator>
      <aerosurface_scale name="fcs/rudder-pos-normalizer">
        <input> fcs/rudder-pos-rad </input>
        <domain> <min> -0.4363 </min> <max> 0.4363 </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/rudder-pos-norm </output>
      </aerosurface_scale>
    </channel>

    <channel name="Throttle">
      <!-- Motor torque (current) limit.  JSBSim's electric engine delivers throttle x max
           power at any RPM and its propeller applies a reaction torque P / max(omega, 0.01):
           power at a stopped propeller would give a one-step torque spike of ~10^5 N m.  A real
           ESC limits the phase current, i.e. the torque, so the power the motor can deliver
           is at most Q_max omega.  Q_max = 8.0 N m (1.4 x the torque at full power and
           6000 RPM), plus 0.05 W to break the propeller away from rest. -->
      <fcs_function name="fcs/throttle-torque-limit-norm">
        <function>
          <sum>
            <product>
              <value> 2.393594e-04 </value>
              <property> propulsion/engine/propeller-rpm </property>
            </product>
            <value> 1.429e-05 </value>
          </sum>
        </function>
      </fcs_function>
      <fcs_function name="fcs/throttle-limited">
        <function>
          <min>
            <property> fcs/throttle-cmd-norm </property>
            <property> fcs/throttle-torque-limit-norm </property>
          </min>
        </function>
        <clipto> <min> 0 </min> <max> 1 </max> </clipto>
        <output> fcs/throttle-pos-norm </output>
      </fcs_function>
    </channel>

    <channel name="Airbrakes">
      <!-- upper and lower plates, 0..1 in 0.5 s; JSBSim's standard speedbrake
           properties carry them -->
      <actuator name="fcs/speedbrake-actuator">
        <input> fcs/speedbrake-cmd-norm </input>
        <rate_limit> 2.0 </rate_limit>
        <clipto> <min> 0 </min> <max> 1 </max> </clipto>
        <output> fcs/speedbrake-pos-norm </output>
      </actuator>
    </channel>

    <channel name="Flaps">
      <!-- plain flaps 0..30 deg, 10 deg/s (full travel in 3 s) -->
      <kinematic name="fcs/flaps-control">
        <input> fcs/flap-cmd-norm </input>
        <traverse>
          <setting> <position> 0 </position> <time> 0 </time> </setting>
          <setting> <position> 30 </position> <time> 3 </time> </setting>
        </traverse>
        <output> fcs/flap-pos-deg </output>
      </kinematic>
      <aerosurface_scale name="fcs/flap-pos-normalizer">
        <input> fcs/flap-pos-deg </input>
        <domain> <min> 0 </min> <max> 30 </max> </domain>
        <range> <min> 0 </min> <max> 1 </max> </range>
        <output> fcs/flap-pos-norm </output>
      </aerosurface_scale>
    </channel>
  </flight_control>

  <aerodynamics>
    <!-- alpha range searched by JSBSim's trim (FGTrimAxis uses these as the alpha control
         limits).  It must end at the stall: the trim brackets wdot = 0 between the limits and
         fails when the post-stall lift drop makes both ends negative. -->
    <alphalimits unit="DEG">
      <min> -10.0 </min>
      <max> 12.0 </max>
    </alphalimits>

    <!-- Derived figures (derive.py): wing lift slope (LL, section slope 5.9/rad)
         4.711/rad, tail lift slope 3.931/rad (Helmbold, AR 4.5),
         downwash d(eps)/d(alpha) = 2 CLa_w/(pi A) = 0.330, aircraft CLalpha
         4.998/rad, stick-fixed neutral point 46.4 % MAC (fuselage
         dCm/dalpha 0.127/rad, Raymer eq. 16.25), CG 30 % MAC,
         static margin 16.4 %. -->

    <function name="aero/function/ground-effect-factor-lift">
      <description>Lift-slope ratio in ground effect: Helmbold slope at aspect ratio A/phi over
        the slope at A, phi from McCormick eq. 9.63 at the wing height (CG height + 0.13 m).</description>
      <table>
        <independentVar> aero/h_b-mac-ft </independentVar>
        <tableData>
             0.000   1.1603
             0.020   1.1152
             0.050   1.0702
             0.080   1.0453
             0.100   1.0350
             0.125   1.0262
             0.150   1.0203
             0.200   1.0131
             0.250   1.0091
             0.300   1.0067
             0.400   1.0040
             0.500   1.0027
             0.750   1.0013
             1.000   1.0007
             1.500   1.0003
        </tableData>
      </table>
    </function>

    <function name="aero/function/ground-effect-factor-drag">
      <description>Induced-drag factor phi = (16 h/b)^2/(1+(16 h/b)^2) (McCormick eq. 9.63),
        h = wing height above ground.</description>
      <table>
        <independentVar> aero/h_b-mac-ft </independentVar>
        <tableData>
             0.000   0.2748
             0.020   0.4667
             0.050   0.6671
             0.080   0.7823
             0.100   0.8308
             0.125   0.8725
             0.150   0.9009
             0.200   0.9357
             0.250   0.9552
             0.300   0.9670
             0.400   0.9801
             0.500   0.9867
             0.750   0.9938
             1.000   0.9964
             1.500   0.9984
        </tableData>
      </table>
    </function>

    <function name="aero/function/cl-wbt">
      <description>Lift coefficient of wing + body + tail at zero elevator, vs alpha (deg) and
        flap (deg).  Linear part: CL0 = 0.304 (wing zero-lift angle -4 deg, 0 deg
        incidence, tail at -2 deg), CLalpha = 4.998/rad.  Flap increments dCL0 =
        0.000, 0.227, 0.362, 0.421 at 0/10/20/30 deg (LL with plain-flap tau
        0.52, DATCOM large-deflection factor).  CLmax = 1.25 clean
        (0.9 x section clmax 1.40, Raymer eq. 12.15) plus Raymer eq. 12.21 dCLmax
        0.000, 0.193, 0.308, 0.358; stall angles
        12.8, 12.5, 12.2, 12.1 deg.  Top of the curve rounded over 4 deg, a 22 %
        drop over 3 deg after stall, then a blend to a flat plate (CN = 1.2 sin alpha).</description>
      <table>
        <independentVar lookup="row">aero/alpha-deg</independentVar>
        <independentVar lookup="column">fcs/flap-pos-deg</independentVar>
        <tableData>
                       0.0      10.0      20.0      30.0
           -90.0   -0.0000   -0.0000   -0.0000   -0.0000
           -45.0   -0.6000   -0.6000   -0.6000   -0.6000
           -30.0   -0.5287   -0.5228   -0.5132   -0.5075
           -24.0   -0.5208   -0.5027   -0.4857   -0.4768
           -20.0   -0.5462   -0.5212   -0.5001   -0.5075
           -18.0   -0.5708   -0.5769   -0.5937   -0.5990
           -16.0   -0.6444   -0.6770   -0.6306   -0.6003
           -14.0   -0.7499   -0.6427   -0.5438   -0.4929
           -12.0   -0.7028   -0.5163   -0.3805   -0.3216
           -10.0   -0.5685   -0.3419   -0.2060   -0.1471
            -8.0   -0.3940   -0.1675   -0.0315    0.0274
            -6.0   -0.2195    0.0070    0.1429    0.2018
            -4.0   -0.0450    0.1815    0.3174    0.3763
            -2.0    0.1295    0.3560    0.4919    0.5508
             0.0    0.3039    0.5305    0.6664    0.7253
             2.0    0.4784    0.7049    0.8409    0.8998
             4.0    0.6529    0.8794    1.0153    1.0742
             6.0    0.8274    1.0539    1.1898    1.2487
             7.0    0.9146    1.1411    1.2771    1.3360
             8.0    1.0019    1.2284    1.3643    1.4232
             9.0    1.0888    1.3124    1.4450    1.5020
            10.0    1.1618    1.3769    1.5044    1.5592
            11.0    1.2129    1.4195    1.5419    1.5946
            12.0    1.2422    1.4404    1.5577    1.6082
            13.0    1.2357    1.3851    1.4695    1.5049
            14.0    1.1441    1.2793    1.3552    1.3869
            15.0    1.0524    1.1735    1.2410    1.2690
            16.0    0.9682    1.0960    1.1690    1.1997
            18.0    0.8856    0.9943    1.0557    1.0815
            20.0    0.8117    0.9012    0.9512    0.9720
            24.0    0.6873    0.7383    0.7652    0.7759
            30.0    0.5452    0.5380    0.5300    0.5256
            45.0    0.6000    0.6000    0.6000    0.6000
            60.0    0.5196    0.5196    0.5196    0.5196
            90.0    0.0000    0.0000    0.0000    0.0000
        </tableData>
      </table>
    </function>

    <function name="aero/function/elevator-eff-rad">
      <description>Effective elevator deflection: deflection times the DATCOM large-deflection
        efficiency (1 to 10 deg, 0.8 at 20, 0.71 at 25 deg).</description>
      <table>
        <independentVar>fcs/elevator-pos-rad</independentVar>
        <tableData>
             -0.4363     -0.30980
             -0.3491     -0.27925
             -0.2618     -0.23562
             -0.1745     -0.17453
             -0.0873     -0.08727
              0.0000      0.00000
              0.0873      0.08727
              0.1745      0.17453
              0.2618      0.23562
              0.3491      0.27925
              0.4363      0.30980
        </tableData>
      </table>
    </function>

    <function name="aero/function/rudder-eff-rad">
      <description>Effective rudder deflection (same efficiency law as the elevator).</description>
      <table>
        <independentVar>fcs/rudder-pos-rad</independentVar>
        <tableData>
             -0.4363     -0.30980
             -0.3491     -0.27925
             -0.2618     -0.23562
             -0.1745     -0.17453
             -0.0873     -0.08727
              0.0000      0.00000
              0.0873      0.08727
              0.1745      0.17453
              0.2618      0.23562
              0.3491      0.27925
              0.4363      0.30980
        </tableData>
      </table>
    </function>

    <function name="aero/function/pb2v">
      <description>Non-dimensional roll rate relative to the air, p_rel b / 2V.</description>
      <product> <property> aero/p-rel-rad_sec </property> <property> aero/bi2vel </property> </product>
    </function>
    <function name="aero/function/qc2v">
      <description>Non-dimensional pitch rate relative to the air, q_rel c / 2V.</description>
      <product> <property> aero/q-rel-rad_sec </property> <property> aero/ci2vel </property> </product>
    </function>
    <function name="aero/function/rb2v">
      <description>Non-dimensional yaw rate relative to the air, r_rel b / 2V.</description>
      <product> <property> aero/r-rel-rad_sec </property> <property> aero/bi2vel </property> </product>
    </function>

    <axis name="LIFT">
      <function name="aero/coefficient/CL_wbt">
        <description>Lift of wing+body+tail (table above) times the ground-effect factor.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/cl-wbt </property>
          <property> aero/function/ground-effect-factor-lift </property>
        </product>
      </function>
      <function name="aero/coefficient/CLsb">
        <description>Airbrake lift loss -0.119 at full travel: section decrement
          -0.40 over y = 0.25..0.80 m through the lifting line.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> fcs/speedbrake-pos-norm </property>
          <value> -0.1186 </value>
        </product>
      </function>
      <function name="aero/coefficient/CLde">
        <description>CL_de = eta_t (St/S) a_t tau_e = 0.273/rad (DATCOM; eta_t 0.9, tau_e
          0.64 for a 40 % chord elevator; c172x 0.347, B+M 0.36).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/elevator-eff-rad </property>
          <value> 0.2733 </value>
        </product>
      </function>
      <function name="aero/coefficient/CLq">
        <description>CL_q = 2 eta_t V_H a_t + 2 CLa_w (h - 0.25) = 4.009 (Etkin 5.5;
          c172x 3.9).  Uses q relative to the air (gust q removed).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/qc2v </property>
          <value> 4.0091 </value>
        </product>
      </function>
      <function name="aero/coefficient/CLadot">
        <description>CL_alphadot = 2 eta_t V_H a_t d(eps)/d(alpha) = 1.169 (Etkin 5.7;
          c172x 1.7).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/alphadot-rad_sec </property>
          <property> aero/ci2vel </property>
          <value> 1.1690 </value>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/coefficient/CD0">
        <description>Parasite + flap + separated-flow drag vs alpha (deg) and flap (deg).
          CD0 = 0.0325 by Raymer's component build-up (12.5) at 28 m/s: wing 0.0091, fuselage pod 0.0032, tail boom 0.0005, horizontal tail 0.0016, vertical tail 0.0011, fixed gear 0.0102, gimbal ball (sphere CD 0.4, d 0.12 m) 0.0038, leakage + protuberances (10 %) 0.0030.
          Flap dCD0 = 0.0000, 0.0010, 0.0179, 0.0349 (Raymer eq. 12.61, plain flap).
          After stall the drag rises smoothly (8 deg) to a flat plate, 1.25 sin^2(alpha).</description>
        <product>
          <property> aero/qbar-area </property>
          <table>
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">fcs/flap-pos-deg</independentVar>
            <tableData>
                           0.0      10.0      20.0      30.0
               -90.0    1.2825    1.2835    1.3004    1.3173
               -45.0    0.6575    0.6585    0.6754    0.6923
               -30.0    0.3450    0.3460    0.3629    0.3798
               -24.0    0.2393    0.2403    0.2485    0.2559
               -20.0    0.1542    0.1094    0.0970    0.1022
               -18.0    0.0904    0.0539    0.0556    0.0689
               -16.0    0.0463    0.0335    0.0504    0.0673
               -14.0    0.0325    0.0335    0.0504    0.0673
               -12.0    0.0325    0.0335    0.0504    0.0673
               -10.0    0.0325    0.0335    0.0504    0.0673
                -8.0    0.0325    0.0335    0.0504    0.0673
                -6.0    0.0325    0.0335    0.0504    0.0673
                -4.0    0.0325    0.0335    0.0504    0.0673
                -2.0    0.0325    0.0335    0.0504    0.0673
                 0.0    0.0325    0.0335    0.0504    0.0673
                 2.0    0.0325    0.0335    0.0504    0.0673
                 4.0    0.0325    0.0335    0.0504    0.0673
                 6.0    0.0325    0.0335    0.0504    0.0673
                 7.0    0.0325    0.0335    0.0504    0.0673
                 8.0    0.0325    0.0335    0.0504    0.0673
                 9.0    0.0325    0.0335    0.0504    0.0673
                10.0    0.0325    0.0335    0.0504    0.0673
                11.0    0.0325    0.0335    0.0504    0.0673
                12.0    0.0325    0.0335    0.0504    0.0673
                13.0    0.0325    0.0343    0.0521    0.0694
                14.0    0.0366    0.0406    0.0596    0.0775
                15.0    0.0474    0.0535    0.0737    0.0920
                16.0    0.0652    0.0729    0.0939    0.1126
                18.0    0.1173    0.1260    0.1472    0.1660
                20.0    0.1742    0.1783    0.1963    0.2135
                24.0    0.2393    0.2403    0.2572    0.2741
                30.0    0.3450    0.3460    0.3629    0.3798
                45.0    0.6575    0.6585    0.6754    0.6923
                60.0    0.9700    0.9710    0.9879    1.0048
                90.0    1.2825    1.2835    1.3004    1.3173
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/coefficient/CDi">
        <description>Induced + lift-dependent profile drag K CL^2, K = 1/(pi e A) = 0.0449,
          e = 0.781 (Raymer eq. 12.48 for straight wings; LL inviscid span efficiency
          0.923), times the ground-effect factor phi.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/ground-effect-factor-drag </property>
          <property> aero/function/cl-wbt </property>
          <property> aero/function/cl-wbt </property>
          <value> 0.0449 </value>
        </product>
      </function>
      <function name="aero/coefficient/CDbeta">
        <description>Drag due to sideslip, 0.25 beta^2 (fuselage and fin cross-flow; of the order
          of c172x's 0.17 |beta| for |beta| &lt; 20 deg).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/beta-rad </property>
          <property> aero/beta-rad </property>
          <value> 0.25 </value>
        </product>
      </function>
      <function name="aero/coefficient/CDsb">
        <description>Airbrake drag 0.0825 at full travel: four plates of
          0.0990 m^2 in all, plate CD 1.0, on the wing area.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> fcs/speedbrake-pos-norm </property>
          <value> 0.0825 </value>
        </product>
      </function>
      <function name="aero/coefficient/CDde">
        <description>Drag due to elevator deflection, 0.06 |de| (c172x value; small).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> fcs/mag-elevator-pos-rad </property>
          <value> 0.06 </value>
        </product>
      </function>
      <function name="aero/coefficient/CDda">
        <description>Profile drag of deflected ailerons, 0.03 |da| per section pair (plain-flap
          profile drag, Raymer 12.61 scaled to the aileron area).</description>
        <product>
          <property> aero/qbar-area </property>
          <sum>
            <abs> <property> fcs/aileron-inner-pos-rad </property> </abs>
            <abs> <property> fcs/aileron-outer-pos-rad </property> </abs>
          </sum>
          <value> 0.03 </value>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/coefficient/CYb">
        <description>CY_beta = -0.374/rad: fin -a_v (Sv/S) = -0.250 (a_v 2.82/rad,
          Helmbold at 1.55 x geometric AR for the end-plate effect, DATCOM), fuselage
          -2 K_i S0/S (DATCOM 5.2.1.1), dihedral -0.0001 Gamma_deg/deg.  c172x -0.31, B+M -0.98.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/beta-rad </property>
          <value> -0.3741 </value>
        </product>
      </function>
      <function name="aero/coefficient/CYdr">
        <description>CY_dr = a_v (Sv/S) tau_r = 0.159/rad (DATCOM, 40 % chord rudder,
          tau_r 0.64); c172x 0.098, B+M 0.17 (opposite sign convention).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/rudder-eff-rad </property>
          <value> 0.1592 </value>
        </product>
      </function>
      <function name="aero/coefficient/CYp">
        <description>CY_p = 2 (z_v/b) CY_beta,v = -0.033 (Etkin 5.6; c172x -0.037).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/pb2v </property>
          <value> -0.0334 </value>
        </product>
      </function>
      <function name="aero/coefficient/CYr">
        <description>CY_r = -2 (l_v/b) CY_beta,v = 0.226 (Etkin 5.6; c172x 0.21).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/rb2v </property>
          <value> 0.2257 </value>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/coefficient/Clb">
        <description>Cl_beta = -0.1192/rad: 5 deg dihedral -0.0835 (LL,
          antisymmetric angle beta*Gamma), shoulder wing -0.0190 (Raymer eq. 16.58),
          fin -0.0167.  c172x -0.089, B+M -0.12.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> -0.1192 </value>
        </product>
      </function>
      <function name="aero/coefficient/Clp">
        <description>Roll damping Cl_p = -0.604 (LL -0.596 + fin + tail; c172x -0.47).
          Uses p relative to the air: (p_aero - autoland/gust-p-rad_sec) b/2V, so a rolling gust
          produces a rolling moment.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/pb2v </property>
          <value> -0.6041 </value>
        </product>
      </function>
      <function name="aero/coefficient/Clr">
        <description>Cl_r = CL/4 (wing, Etkin 5.6 strip estimate for a straight wing) + fin
          0.0150; c172x 0.08-0.19 with alpha.  Uses r relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rb2v </property>
          <sum>
            <product> <value> 0.25 </value> <property> aero/function/cl-wbt </property> </product>
            <value> 0.0150 </value>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Clda-inner">
        <description>Inner aileron section (y = 0.85..1.2 m, 20 % chord):
          Cl_da = 0.1250/rad (LL with tau 0.47).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> fcs/aileron-inner-pos-rad </property>
          <value> 0.1250 </value>
        </product>
      </function>
      <function name="aero/coefficient/Clda-outer">
        <description>Outer aileron section (y = 1.2..1.55 m, 20 % chord):
          Cl_da = 0.1450/rad (LL).  Both sections together 0.270/rad
          (c172x 0.23); full deflection 15 deg gives pb/2V ~
          0.117.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> fcs/aileron-outer-pos-rad </property>
          <value> 0.1450 </value>
        </product>
      </function>
      <function name="aero/coefficient/Cldr">
        <description>Cl_dr = CY_dr z_v/b = 0.0106 (c172x 0.0147).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rudder-eff-rad </property>
          <value> 0.0106 </value>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/coefficient/Cm_alpha">
        <description>Cm(alpha) about the CG = Cm0 + Cm_alpha sin(alpha) + stall break.
          Cm0 = 0.0290 (section cm_c/4 -0.09, wing lift ahead of the CG, tail at -2 deg
          incidence); Cm_alpha = -CLalpha (h_n - h) = -0.822/rad (c172x -1.8, B+M -0.38);
          -0.10 nose-down break over 5 deg from 1 deg before the clean stall.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <table>
            <independentVar>aero/alpha-deg</independentVar>
            <tableData>
                -90.0000       0.8508
                -45.0000       0.6101
                -30.0000       0.4399
                -24.0000       0.3633
                -20.0000       0.3101
                -18.0000       0.2830
                -16.0000       0.2555
                -14.0000       0.2278
                -12.0000       0.1999
                -10.0000       0.1717
                 -8.0000       0.1434
                 -6.0000       0.1149
                 -4.0000       0.0863
                 -2.0000       0.0577
                  0.0000       0.0290
                  2.0000       0.0003
                  4.0000      -0.0283
                  6.0000      -0.0569
                  7.0000      -0.0712
                  8.0000      -0.0854
                  9.0000      -0.0996
                 10.0000      -0.1137
                 11.0000      -0.1278
                 12.0000      -0.1450
                 13.0000      -0.1790
                 14.0000      -0.2129
                 15.0000      -0.2468
                 16.0000      -0.2806
                 18.0000      -0.3250
                 20.0000      -0.3521
                 24.0000      -0.4053
                 30.0000      -0.4819
                 45.0000      -0.6521
                 60.0000      -0.7827
                 90.0000      -0.8928
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/coefficient/Cmde">
        <description>Cm_de = -eta_t V_H a_t tau_e = -1.124/rad (DATCOM; c172x -1.28, B+M -0.5).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/function/elevator-eff-rad </property>
          <value> -1.1244 </value>
        </product>
      </function>
      <function name="aero/coefficient/Cmq">
        <description>Pitch damping Cm_q = -2 eta_t V_H a_t l_t/c - 0.5 = -15.06 (Etkin 5.5;
          c172x -12.4).  Uses q relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/function/qc2v </property>
          <value> -15.0560 </value>
        </product>
      </function>
      <function name="aero/coefficient/Cmadot">
        <description>Cm_alphadot = -2 eta_t V_H a_t (l_t/c) d(eps)/d(alpha) = -4.81
          (Etkin 5.7; c172x -5.2).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/alphadot-rad_sec </property>
          <property> aero/ci2vel </property>
          <value> -4.8096 </value>
        </product>
      </function>
      <function name="aero/coefficient/CmDf">
        <description>Flap pitching moment 0.0000, -0.0172, -0.0275, -0.0320 at 0/10/20/30 deg:
          section dcm = -0.25 dcl (thin aerofoil, 25 % flap), the lift increment ahead of the CG,
          and the extra downwash 2 dCL/(pi A) on the tail (c172x: -0.06 at 30 deg).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <table>
            <independentVar>fcs/flap-pos-deg</independentVar>
            <tableData>
                  0.0000       0.0000
                 10.0000      -0.0172
                 20.0000      -0.0275
                 30.0000      -0.0320
            </tableData>
          </table>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/coefficient/Cnb">
        <description>Cn_beta = 0.0901/rad: fin -CY_beta,v l_v/b, fuselage -0.0178
          (Raymer eq. 16.48), tractor propeller -0.005.  c172x 0.065, B+M 0.25.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> 0.0901 </value>
        </product>
      </function>
      <function name="aero/coefficient/Cnp">
        <description>Cn_p = -0.0601 CL (wing, LL with the tilt of the lift vector)
          + fin 2 l_v z_v/b^2 CY_beta,v = -0.0150.  c172x -0.03.  p relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/pb2v </property>
          <sum>
            <product> <value> -0.0601 </value> <property> aero/function/cl-wbt </property> </product>
            <value> -0.0150 </value>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Cnr">
        <description>Yaw damping Cn_r = fin 2 (l_v/b)^2 CY_beta,v = -0.1017 + wing
          -(CD0/4 + 0.02 CL^2) (Etkin 5.6 / DATCOM).  c172x -0.099, B+M -0.35.  r relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rb2v </property>
          <sum>
            <value> -0.1099 </value>
            <product>
              <value> -0.02 </value>
              <property> aero/function/cl-wbt </property>
              <property> aero/function/cl-wbt </property>
            </product>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Cnda">
        <description>Adverse yaw from the induced drag of the aileron load, proportional to CL (LL):
          inner -0.0143 CL, outer -0.0234 CL per rad.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/cl-wbt </property>
          <sum>
            <product> <value> -0.0143 </value> <property> fcs/aileron-inner-pos-rad </property> </product>
            <product> <value> -0.0234 </value> <property> fcs/aileron-outer-pos-rad </property> </product>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Cndr">
        <description>Cn_dr = -CY_dr l_v/b = -0.0717/rad (c172x -0.043, B+M -0.032).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rudder-eff-rad </property>
          <value> -0.0717 </value>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
