# Table service in a different generated restaurant for every seed (restaurants.yaml, the
# same rooms and diners, docs/worlds.md#generated-rooms) with orders at 40 an hour from every
# table of the room (t1, t2 ...), 1 to 3 drinks each (docs/serving.md#table-service):
# `waiterbt sweep missions/tables.yaml --world missions/worlds/restaurants_tables.yaml`.
world: restaurants tables
generate: {kind: restaurant, guests: crowded}
orders:
  - stream: {rate: 40 /h, drinks: [1, 3]}
