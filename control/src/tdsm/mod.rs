//! Time-delay sensory mapping: delayed IMU features, one small MLP per gait phase, training and evaluation.
