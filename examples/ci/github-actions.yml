# Example pipeline: plan every job in jobs/, verify the programs, keep the KRL files as artefacts.
# Copy to .github/workflows/krl.yml in the repository that holds your jobs.
name: krl
on: [push, pull_request]
jobs:
  plan:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install rmp
        run: python -m pip install "rmp @ git+https://example.invalid/rmp.git"  # or: pip install .
      - name: Plan and verify every job (fails on a bad or infeasible job)
        run: bash examples/plan_all.sh jobs build 2
      - name: Keep the KRL programs and summaries
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: krl-programs
          path: |
            build/*/*.src
            build/*/*.dat
            build/*/summary.json
            build/summary.jsonl
