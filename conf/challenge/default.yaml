# Robot-navigation challenge (crowdkit.challenge). The default is the small grid (16 scenarios
# x 3 controllers, about a minute on 2 cores); the full 160-scenario grid:
#   python -m pipelines.run -m +experiment=umans_challenge hydra/launcher=joblib \
#     challenge.flows=[facing],[same],[crossing],[random] challenge.seeds=[0,1,2,3,4]
densities: [0.2, 0.5, 1.0, 1.5]   # persons / m^2
flows: [facing, crossing]         # facing | same | crossing | random
layouts: [open, s_corridor]       # open (12 x 8 m torus) | pillars | s_corridor (walls, pillars, standing people)
seeds: [0]
policy: SocialForces              # any shipped crowd policy (crowdkit/sim/scenarios/policies/)
crowd_reacts: true                # does the crowd see the robot?
controllers: [straight, dwa, rvo]
time_limit_s: 60.0
dt_s: 0.1
robot: {radius_m: 0.35, max_speed_mps: 1.0, max_accel_mps2: 1.0}
workers: 1                        # processes for the episodes of this job
lidar_every: 0                    # store a simulated LiDAR scan every n steps (0: none)
