# A motion model, written by `sw model` from 53 log(s).
# Per motion and parameter value: one loop's displacement in the chair's frame at the
# loop's start (mean and covariance of dx, dy in m and dyaw in deg) and its duration; the
# fit is the parameter's effect (polynomials in the value, highest power first).
# `sw plan` and `sw go` compose the motions from it (--model FILE).
format: 1
backend: mock
robot: musashi_olegs
thresholds: null
motions:
  move_backward:
    file: ../move_backward.sw
    param: {name: shorten, unit: deg, lower: 0.0, upper: 36.0}
    samples:
    - value: 0.0
      loops: 3
      mean: [-0.148793, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 14.6
      duration_std_s: 2.905
    - value: 3.0
      loops: 3
      mean: [-0.142925, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 15.067
      duration_std_s: 2.444
    - value: 6.0
      loops: 3
      mean: [-0.13646, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 13.667
      duration_std_s: 0.643
    - value: 9.0
      loops: 3
      mean: [-0.129389, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 10.8
      duration_std_s: 0.0
    - value: 12.0
      loops: 3
      mean: [-0.121704, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 12.467
      duration_std_s: 4.536
    - value: 15.0
      loops: 3
      mean: [-0.113403, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 9.867
      duration_std_s: 1.222
    - value: 18.0
      loops: 3
      mean: [-0.104486, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 8.733
      duration_std_s: 0.808
    - value: 21.0
      loops: 3
      mean: [-0.094957, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 9.067
      duration_std_s: 0.462
    - value: 24.0
      loops: 3
      mean: [-0.084825, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 8.333
      duration_std_s: 1.553
    - value: 27.0
      loops: 3
      mean: [-0.0741, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 6.667
      duration_std_s: 0.231
    - value: 30.0
      loops: 3
      mean: [-0.062799, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 6.467
      duration_std_s: 0.808
    - value: 33.0
      loops: 3
      mean: [-0.050941, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 4.933
      duration_std_s: 0.231
    - value: 36.0
      loops: 3
      mean: [-0.038548, 0.0, 0.0]
      cov:
      - [7.21983e-06, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 4.6
      duration_std_s: 0.872
    fit:
      degree: 2
      dx: [3.3393e-05, 0.001863983, -0.148834637]
      dy: [0.0, 0.0, 0.0]
      dyaw: [0.0, 0.0, 0.0]
      duration_s: [0.001050561, -0.33257659, 15.149626374]
      rms: [4.5e-05, 0.0, 0.0, 0.706684]
  move_forward:
    file: ../move_forward.sw
    param: {name: shorten, unit: deg, lower: 0.0, upper: 33.0}
    samples:
    - value: 0.0
      loops: 3
      mean: [0.201383, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 17.133
      duration_std_s: 1.172
    - value: 3.0
      loops: 3
      mean: [0.188091, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 17.667
      duration_std_s: 1.701
    - value: 6.0
      loops: 3
      mean: [0.174284, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 16.2
      duration_std_s: 0.917
    - value: 9.0
      loops: 3
      mean: [0.16, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 15.133
      duration_std_s: 0.808
    - value: 12.0
      loops: 3
      mean: [0.145277, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 13.8
      duration_std_s: 1.4
    - value: 15.0
      loops: 3
      mean: [0.130156, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 13.0
      duration_std_s: 1.311
    - value: 18.0
      loops: 3
      mean: [0.114678, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 12.067
      duration_std_s: 1.501
    - value: 21.0
      loops: 3
      mean: [0.098885, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 11.667
      duration_std_s: 0.643
    - value: 24.0
      loops: 3
      mean: [0.082822, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 9.933
      duration_std_s: 0.833
    - value: 27.0
      loops: 3
      mean: [0.066532, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 9.667
      duration_std_s: 0.577
    - value: 30.0
      loops: 3
      mean: [0.050059, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 9.133
      duration_std_s: 0.757
    - value: 33.0
      loops: 3
      mean: [0.033449, 0.0, 0.0]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      duration_s: 8.2
      duration_std_s: 1.4
    fit:
      degree: 2
      dx: [-1.8524e-05, -0.004498692, 0.201726324]
      dy: [0.0, 0.0, 0.0]
      dyaw: [0.0, 0.0, 0.0]
      duration_s: [0.001309024, -0.339388944, 17.903142857]
      rms: [0.000219, 0.0, 0.0, 0.395389]
  rotate_left:
    file: ../rotate_left.sw
    param: {name: narrow, unit: deg, lower: 0.0, upper: 26.0}
    samples:
    - value: 0.0
      loops: 3
      mean: [0.0, 0.0, 23.506667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 8.667
      duration_std_s: 0.833
    - value: 2.0
      loops: 3
      mean: [0.0, 0.0, 21.866667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 8.0
      duration_std_s: 1.058
    - value: 4.0
      loops: 3
      mean: [0.0, 0.0, 20.226667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 7.733
      duration_std_s: 1.286
    - value: 6.0
      loops: 3
      mean: [0.0, 0.0, 18.586667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 7.333
      duration_std_s: 1.286
    - value: 8.0
      loops: 3
      mean: [0.0, 0.0, 16.946667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.667
      duration_std_s: 0.833
    - value: 10.0
      loops: 3
      mean: [0.0, 0.0, 15.306667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 7.733
      duration_std_s: 0.462
    - value: 12.0
      loops: 3
      mean: [0.0, 0.0, 13.666667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.0
      duration_std_s: 1.386
    - value: 14.0
      loops: 3
      mean: [0.0, 0.0, 12.026667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.0
      duration_std_s: 0.693
    - value: 16.0
      loops: 3
      mean: [0.0, 0.0, 10.386667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.4
      duration_std_s: 2.078
    - value: 18.0
      loops: 3
      mean: [0.0, 0.0, 8.746667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.133
      duration_std_s: 2.663
    - value: 20.0
      loops: 3
      mean: [0.0, 0.0, 7.106667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.933
      duration_std_s: 1.007
    - value: 22.0
      loops: 3
      mean: [0.0, 0.0, 5.466667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.8
      duration_std_s: 0.8
    - value: 24.0
      loops: 3
      mean: [0.0, 0.0, 3.826667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.667
      duration_std_s: 0.462
    - value: 26.0
      loops: 3
      mean: [0.0, 0.0, 2.186667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.267
      duration_std_s: 0.833
    fit:
      degree: 2
      dx: [0.0, 0.0, 0.0]
      dy: [0.0, 0.0, 0.0]
      dyaw: [0.0, -0.82, 23.506667]
      duration_s: [-0.000272321, -0.150863599, 8.405878571]
      rms: [0.0, 0.0, 0.0, 0.391109]
  rotate_right:
    file: ../rotate_right.sw
    param: {name: narrow, unit: deg, lower: 0.0, upper: 26.0}
    samples:
    - value: 0.0
      loops: 3
      mean: [0.0, 0.0, -23.506667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 8.533
      duration_std_s: 0.611
    - value: 2.0
      loops: 3
      mean: [0.0, 0.0, -21.866667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 8.267
      duration_std_s: 1.222
    - value: 4.0
      loops: 3
      mean: [0.0, 0.0, -20.226667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 8.8
      duration_std_s: 1.744
    - value: 6.0
      loops: 3
      mean: [0.0, 0.0, -18.586667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 7.2
      duration_std_s: 1.058
    - value: 8.0
      loops: 3
      mean: [0.0, 0.0, -16.946667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 7.467
      duration_std_s: 1.514
    - value: 10.0
      loops: 3
      mean: [0.0, 0.0, -15.306667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.8
      duration_std_s: 0.4
    - value: 12.0
      loops: 3
      mean: [0.0, 0.0, -13.666667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.267
      duration_std_s: 0.611
    - value: 14.0
      loops: 3
      mean: [0.0, 0.0, -12.026667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.133
      duration_std_s: 2.309
    - value: 16.0
      loops: 3
      mean: [0.0, 0.0, -10.386667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 6.133
      duration_std_s: 0.611
    - value: 18.0
      loops: 3
      mean: [0.0, 0.0, -8.746667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.933
      duration_std_s: 0.833
    - value: 20.0
      loops: 3
      mean: [0.0, 0.0, -7.106667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.533
      duration_std_s: 0.833
    - value: 22.0
      loops: 3
      mean: [0.0, 0.0, -5.466667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.4
      duration_std_s: 0.4
    - value: 24.0
      loops: 3
      mean: [0.0, 0.0, -3.826667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 4.0
      duration_std_s: 1.744
    - value: 26.0
      loops: 3
      mean: [0.0, 0.0, -2.186667]
      cov:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.896533]
      duration_s: 3.467
      duration_std_s: 1.514
    fit:
      degree: 2
      dx: [0.0, 0.0, 0.0]
      dy: [0.0, 0.0, 0.0]
      dyaw: [-0.0, 0.82, -23.506667]
      duration_s: [-0.00118956, -0.173323077, 8.741057143]
      rms: [0.0, 0.0, 0.0, 0.31126]
