name: &loop recursive
robot: &r
  kind: planar
  links: [*r]
