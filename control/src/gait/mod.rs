//! The TDSM paper's cycloid pendulum-function gait and the D-H inverse kinematics of the NAO leg.
