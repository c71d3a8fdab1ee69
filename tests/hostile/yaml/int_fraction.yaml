sim:
  contact_substeps: 2.5
