# LCM across the hosts of one LAN segment (ttl=1). Every host needs a multicast route on
# its LAN interface ("ip route add 224.0.0.0/4 dev eth0"). Use the same file on every host.
lcm:
  url: "udpm://239.255.76.67:7667?ttl=1"
  queue_capacity: 256
  # Authenticated messages (README, "Security on a LAN"): the deployment key, made once with
  # "sgad-keygen --out /etc/selfgad/lcm.key" and copied (mode 0600) to every host. Every
  # message carries a MAC, a session, a sequence number and its send time; receivers drop
  # anything unauthenticated, replayed, or sent further than max_clock_skew_s from their clock.
  key_file: "/etc/selfgad/lcm.key"
  max_clock_skew_s: 2.0
  max_auth_sessions: 256
