# Workflow settings: which study cases to build and at which resolution.
# Cases are files data/cases/<name>.yaml; resolution profiles are defined below.
cases: [paper]
profile: paper
profiles:
  paper:
    description: "Resolution used for the published figures"
  ci:
    description: "Reduced resolution for continuous integration"
