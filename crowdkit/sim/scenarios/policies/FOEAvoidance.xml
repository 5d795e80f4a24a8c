<?xml version="1.0" encoding="utf-8"?>
<Policies>
	<Policy id="0" OptimizationMethod="gradient" RelaxationTime="0.5">
		<costfunction coeff="3" range="5" name="FOEAvoidance" />
		<costfunction name="GoalReachingForce" />
	</Policy>
</Policies>
