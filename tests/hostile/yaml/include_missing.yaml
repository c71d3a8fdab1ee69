include: no_such_file.yaml
