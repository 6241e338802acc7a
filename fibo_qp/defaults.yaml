# fibo_qp default configuration. A user's --config file is merged over this (and over the robot folder's
# config.yaml); only the keys it names change. Units in brackets.

robot: lab_arm            # model folder under models/ (the --robot option)

canvas:
  origin: [0.19, -0.065, 0.0]  # world position [m] of the first glyph's baseline-left corner
  u: [0.0, 1.0, 0.0]           # writing direction, a unit vector in the plane
  normal: [0.0, 0.0, 1.0]      # plane normal, pointing from the surface toward the pen
  letter_height: 0.04          # cap height [m]
  letter_spacing: 0.25         # gap between glyphs [letter heights]
  lift: 0.01                   # how far the pen retreats from the plane between strokes [m]
  line_spacing: 1.6            # distance between the baselines of two lines of text (a newline in TEXT) [letter heights]
  fit: shrink                  # out of reach: shrink (the largest letter height, to 0.1 mm, and an origin moved in the plane that reach every point) | none (an error)
  min_letter_height: 0.005     # the smallest letter height (or svg.height) that fitting may choose [m]

text:
  font: fibo                   # fibo (the repository's letters/) or a Hershey font: futural, rowmans, scripts, ... (fibo-qp letters --font NAME)
  stroke_order: shortest       # shortest: strokes ordered and turned to shorten the pen-up travel | given: as written

svg:
  height: 0.04                 # height of an SVG drawing's bounding box on the canvas (fibo-qp draw --svg FILE) [m]

sim:
  control_rate: 500.0      # control ticks per second [Hz]: generator, IK, tracker, trace row
  physics_rate: 2000.0     # physics steps per second [Hz]; a whole multiple of control_rate

tracker:
  kp: 20.0                 # proportional gain [1/s], a scalar or one value per joint
  ki: 100.0                # integral gain [1/s²], a scalar or one value per joint

ik:
  backend: qp              # qp | analytic (the --ik option)
  solver: daqp             # QP solver: daqp | osqp | proxqp | quadprog (those installed)
  branch: up               # analytic IK elbow branch: up | down
  position_cost: 1.0       # pen position task cost [cost/m]
  orientation_cost: 0.0    # pen orientation task cost [cost/rad] (0 for the 3-joint arm)
  axis_cost: 0.0           # pen axis task cost [cost/rad]: keeps the pen's axis (pen_tip's z) along the canvas normal, into it; 0 = off (a robot folder's config.yaml sets it)
  plane_cost: 100.0        # pen-to-canvas distance task cost [cost/m]: keeps the pen on the plane first when the QP cannot meet the whole target
  posture_cost: 0.001      # posture task toward home [cost/rad]
  damping: 1.0e-6          # Levenberg-Marquardt damping of the QP [cost]
  velocity_limit_scale: 1.0  # QP joint-velocity limit as a fraction of the robot's limit

trajectory:
  pen_speed: 0.1           # pen speed limit [m/s] while drawing, lowering and raising
  travel_speed: 0.2        # pen speed limit [m/s] on pen-up moves across the canvas (travel, home)
  pen_acceleration: 1.0    # pen acceleration limit [m/s²]
  pen_jerk: 30.0           # pen jerk limit [m/s³] while drawing, lowering and raising
  travel_jerk: 100.0       # pen jerk limit [m/s³] on pen-up moves across the canvas (travel, home)
  joint_limit_margin: 0.9  # fraction of each joint's velocity and acceleration limit that timing may use
  samples_per_segment: 32  # samples of a segment's joint-space image used to time it
  hops: blended            # blended: raise, travel and lower as one smooth move (within `lift` of the stroke ends the
                           # pen may be lower than `lift`); straight: three straight moves, stopping above the paper
  corner_tolerance: 0.00005  # [m] a stroke's corner may be rounded by a tangent arc this close to it (0: never)
  corner_max_angle: 60.0   # [deg] corners turning by more than this are not rounded: the pen stops there
  home_legs: task          # task: the legs from and back to home are task-space paths; joint: a joint-space line or
                           # Bézier where faster and within the clearance rule (checked sample by sample); `plan`
                           # writes task-space legs (via-point files hold linear moves only)

scheduler:
  proximity: task          # task | joint: where the proximity detector measures
  epsilon: 0.0001          # task-space proximity tolerance ‖p_f − FK(q)‖ [m]
  epsilon_joint: 0.0005    # joint-space proximity tolerance ‖IPK(p_f) − q‖ [rad] (≈ 0.1 mm at the pen)
  timeout: 1.0             # extra time after a move's duration before its via point counts as missed [s]

report:
  max_path_error_mm: 0.3   # pen-down in-plane path error budget [mm]; above it the report flags a violation
  max_off_plane_mm: 0.2    # pen-down distance-from-plane budget [mm]
  velocity_tolerance: 1.02 # allowed peak measured |dq| as a multiple of each joint's velocity limit
  clearance_tolerance_mm: 0.2  # how far below `lift` the pen may dip while travelling [mm]
  max_pen_axis_error_deg: 2.0  # pen-down angle budget between the pen axis and the canvas normal [deg] (when ik.axis_cost > 0)

run:                       # fibo-qp run of the lab's via-point files (docs/via-points.md)
  offset: [0.0, 0.0, 0.0]  # added to every point of the file [m, world], to place it in this robot's workspace

faults:                    # injected faults, to test robustness (all off by default; fibo_qp/control/faults.py)
  push_force: [0.0, 0.0, 0.0]  # external force on the pen's link during the push [N, world]
  push_start: 0.0          # when the push starts [s]
  push_duration: 0.0       # how long it lasts [s] (0: no push)
  joint_noise: 0.0         # σ of Gaussian noise on the measured joint positions [rad]
  joint_velocity_noise: 0.0  # σ of Gaussian noise on the measured joint velocities [rad/s]
  noise_seed: 0            # seed of the noise (runs stay deterministic)
  actuator_lag: 0.0        # time constant of a first-order lag between command and actuator [s] (0: none)
  actuator_limit: 1.0      # the actuators reach only this fraction of the velocity limit
  ik_failure_at: -1.0      # at this time [s] the QP's reference is put outside the joint range: infeasible (-1: never)
  stall_joint: ""          # this joint's actuator holds it still from stall_at on ("": none)
  stall_at: 0.0            # when the joint stalls [s]
