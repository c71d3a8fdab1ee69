include: include_self.yaml
release:
  height: 3
