vimu_profile: 1
name: course set 1 + Gauss-Markov
description: vio_data_simulation's course set 1 (N, K) with one Gauss-Markov bias process per axis
rate_hz: 200
gyro_full_scale_dps: 2000
accel_full_scale_g: 8
gravity_m_s2: 9.81
gyro:
  output_lsb: 0
  all:
    white_noise_density: 0.015
    bias_random_walk: 5.0e-5
    gauss_markov:
      - {sigma: 0.002, time_s: 60}
accel:
  output_lsb: 0
  all:
    white_noise_density: 0.019
    bias_random_walk: 5.0e-4
    gauss_markov:
      - {sigma: 0.01, time_s: 30}
