# expect: 3:10: byte 0xe9 is not valid UTF-8 text
mission: cafÃ©
tree: café
