name: self
stages: &x [*x]
