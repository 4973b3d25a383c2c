# expect: 6:18: 'synchronise' applies only to policy success_on_all
mission: parallel
tree:
  parallel:
    policy: success_on_one
    synchronise: true
    children: [dock, serve]
