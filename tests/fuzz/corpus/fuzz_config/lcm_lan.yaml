# LCM across the hosts of one LAN segment (ttl=1). Every host needs a multicast route on
# its LAN interface ("ip route add 224.0.0.0/4 dev eth0"). Use the same file on every host.
lcm:
  url: "udpm://239.255.76.67:7667?ttl=1"
  queue_capacity: 256
