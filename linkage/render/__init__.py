"""Off-screen videos of the MuJoCo twin: GL backend choice, scene, overlays, frames, MP4 encoding."""
