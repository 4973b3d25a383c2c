# expect: 3:7: YAML tag '!!python/object/apply:os.system' is not allowed
mission: smuggle
tree: !!python/object/apply:os.system ["echo hi"]
