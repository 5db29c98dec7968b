# Velocity with uncertainty: row-major 6x6 covariance.
Twist twist
float64[36] covariance
