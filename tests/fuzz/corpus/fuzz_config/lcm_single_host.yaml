# LCM on one machine: multicast stays on the host (ttl=0). Needs a multicast route on lo
# ("ip route add 224.0.0.0/4 dev lo"). Works with every sgad executable: --config this file.
lcm:
  url: "udpm://239.255.76.67:7667?ttl=0"
  queue_capacity: 256
