# sgad-policy (a PolicyNodeConfig) for a recorded session replayed with lcm-logplayer:
#   sgad-policy --config configs/service/replay.yaml --checkpoint M.h5 &
#   lcm-logplayer --regexp='SGAD_OBS_.*' --speed=100 session.lcmlog
# A recording's timestamps are old, so staleness is not checked (0: no check), and the
# subscription queue is deep enough for a recording played back-to-back. Every queued
# decision is answered in order, so the chunks equal the recorded ones at any speed.
server:
  max_obs_age_s: 0
lcm:
  queue_capacity: 100000
