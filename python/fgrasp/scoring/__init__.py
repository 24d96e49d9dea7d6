"""`fgrasp score`: grasp files in, per-grasp metrics out, in chunks that survive a kill."""
