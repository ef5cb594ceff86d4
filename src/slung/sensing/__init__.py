"""What the vehicle knows: sensors sampled from the true state and the estimator that turns
them into the state the controllers are fed (docs/sensing.md).

``spec.py`` (the ``[sensors]`` and ``[estimator]`` tables), ``noise.py`` (reproducible
Gaussian noise in the kernels), ``sensors.py`` (IMU, position fix, encoder, with rates and
latencies), ``ekf.py`` (the extended Kalman filter). Imports only ``slung.plant`` and
``slung.layout``.
"""

from slung.sensing.spec import EncoderSpec, EstimatorSpec, IMUSpec, PositionSpec, SensorsSpec

__all__ = ["EncoderSpec", "EstimatorSpec", "IMUSpec", "PositionSpec", "SensorsSpec"]
