# Paper 002's 2-DOF rotor (amb_2dof.yaml: 10 um mass-centre offset, 314.16 rad/s = 50 Hz at
# start) slowed to 282.74 rad/s (45 Hz) over 0.2 s from plant time 12 s: the unbalance
# compensator tuned to 50 Hz cancels the whirl only at its design speed (eq. 33), so the whirl
# comes back at 45 Hz. Ideal sensors; the unbalance is the rig's own.

scenario:
  name: amb_speed_step
  description: rotor speed 50 Hz -> 45 Hz at t = 12 s (0.2 s ramp), the rig's own unbalance

disturbances: []

rotor_speed:
  - {at_s: 12.0, speed_rad_s: 282.743, ramp_s: 0.2}
