%YAML:1.0
---
# Han" }
  { id: ci}
аг -1
  _s: 60.
