# expect: 3:7: YAML tag '!dock' is not allowed
mission: smuggle
tree: !dock {}
