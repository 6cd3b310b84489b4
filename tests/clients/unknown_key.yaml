lcm:
  urll: "memq://"
