"""auv_mj: a MuJoCo testbed for tuning and validating MPC depth and heading control of the NPS AUV II."""

__version__ = "0.1.0"
