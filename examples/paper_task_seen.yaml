# The paper's obstacle-avoidance task (examples/paper_task.yaml) with its obstacles seen, not declared: the
# same scene, but the controller learns of the obstacles only from a depth camera (issue 30). Lengths in mm,
# time in s.
name: paper-obstacle-avoidance-seen

# The goal frame {x', y', z'} sits at the target (located by a camera); its fixed pose in the robot base
# frame (mm, roll-pitch-yaw in degrees). x' points up: the motion is in the horizontal y'-z' plane, and
# x' stays nearly constant (< 10 mm), as in the paper. The paper does not say where its arm stands; this
# pose suits the simulated KUKA iiwa 14 (`lspbd simulate`): its base axis is at y' = -100, z' = -650, so the
# demonstrations run 0.5-0.73 m from it (within reach with the tool pointing down), clear of the
# obstacles, and every start with z' <= -80 is reachable.
frame:
  position: [483, -446, 250]
  rpy: [0, -90, 146]
axes: [x, y, z]            # the demonstration columns holding x', y', z'

tool: {diameter: 120}      # the end-effector; obstacles are inflated by half of it
limits: {speed: 50, acceleration: 20}   # the paper's velocity characteristic

boundary: {min: [-150, -700, -1100], max: [150, 150, 150]}

# Cylinder of diameter 40 mm and a cuboid with an 80 x 40 mm top, centres 350 mm apart. Their axes are
# vertical (x'), so the motion passes them in the y'-z' plane.
obstacles:
  - {name: cylinder, type: cylinder, center: [0, -400, -300], axis: [1, 0, 0], radius: 20, height: 200, known: false}
  - {name: cuboid, type: cuboid, center: [0, -71.1, -419.7], size: [200, 40, 80], known: false}

# Both obstacles are unknown to the controller (known: false): the reproduction sees them only through this
# depth camera 1.1 m above the workspace, looking down the obstacles' axes (x'), with a RealSense D435's
# defaults at 160 x 120 (87 deg, 30 Hz, 2 mm noise, 2% dropouts, 33 ms latency). docs/design.md, "Perception".
sensors:
  - {type: depth_camera, position: [1100, -350, -450], look_at: [0, -350, -450], up: [0, 0, 1], resolution: [160, 120]}

# The paper's 50 starts: y' = -600, z' from -1000 in steps of 20 mm.
starts:
  line: {from: [0, -600, -1000], to: [0, -600, -20], step: 20}

demonstrations:
  file: paper_demos.csv     # two kinesthetic demonstrations, recorded at 100 Hz (generator below, seed 1)
  training_rate: 2          # Hz: downsampled before differencing (see docs/paper-replica.md)
  generator:
    seed: 1
    rate: 100
    speed: 30
    speed_variation: 0.3
    ramp: 2.0
    via_jitter: [1, 6, 6]    # sd per axis (x' is the height: a hand varies less there)
    noise: 0.2
    tremble: [15, 8, 4]
    tremble_duration: 1.2
    hold: 0.5
    paths:
      - [[0, -600, -520], [1, -585, -380], [2, -540, -220], [2, -440, -90], [1, -280, -10], [1, -120, 8], [0, 0, 0]]
      - [[0, -600, -160], [-1, -520, -50], [-2, -380, 0], [-1, -200, 15], [0, 0, 0]]

model: {type: ds2, sigma: 300, C: 16}

reproduction:
  dt: 0.05                  # s; the position recursion steps at the training period instead
  t_max: 120
  tol: 1.0
  pace: false               # the paper's unguarded motion (its velocity characteristic is an explicit limit)
  velocity_field: {radius: 40, mode: radial}

experiment:
  draws: 10
  start_window: 2.0
