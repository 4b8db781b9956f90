# Example GitLab CI job: plan every job in jobs/, verify, keep the KRL files as artefacts.
plan-krl:
  image: python:3.11
  script:
    - python -m pip install .
    - bash examples/plan_all.sh jobs build 2
  artifacts:
    when: always
    paths:
      - build/*/*.src
      - build/*/*.dat
      - build/*/summary.json
      - build/summary.jsonl
