# AMCL for the differential-drive weeding robot with an RPLIDAR A1 (360 deg, 0.15-12 m, 8 Hz).
# Frames per REP 105: map -> odom (published by amcl) -> base_link -> laser.
use_map_topic: true
global_frame_id: map
odom_frame_id: odom
base_frame_id: base_link
tf_broadcast: true
transform_tolerance: 0.2        # [s] future-dating of map->odom
gui_publish_rate: 5.0           # [Hz] particle cloud
save_pose_rate: 0.5             # [Hz]

# Particle filter
min_particles: 500
max_particles: 3000
kld_err: 0.01
kld_z: 0.99
update_min_d: 0.10              # [m] translation before a filter update
update_min_a: 0.20              # [rad] rotation before a filter update
resample_interval: 1
recovery_alpha_slow: 0.001
recovery_alpha_fast: 0.1

# Odometry: differential drive (STM32 wheel odometry)
odom_model_type: diff-corrected
odom_alpha1: 0.2                # rotation noise from rotation
odom_alpha2: 0.2                # rotation noise from translation
odom_alpha3: 0.2                # translation noise from translation
odom_alpha4: 0.2                # translation noise from rotation

# Laser: RPLIDAR A1
laser_model_type: likelihood_field
laser_min_range: 0.15           # [m] A1 minimum range
laser_max_range: 12.0           # [m] A1 maximum range
laser_max_beams: 90             # beams used per update (of the A1's ~360 per revolution)
laser_z_hit: 0.90
laser_z_short: 0.05
laser_z_max: 0.05
laser_z_rand: 0.10
laser_sigma_hit: 0.05           # [m] A1 range noise is ~1% of range
laser_lambda_short: 0.1
laser_likelihood_max_dist: 2.0  # [m]
